// Persistence of the DEM engine (dem/simulation.hpp): the checkpoint in the field-by-field format
// of dem/checkpoint.hpp (a restart continues bit for bit) and the bed CSV.
#include "dem/checkpoint.hpp"

#include <fmt/format.h>

#include <cstdint>
#include <cstring>
#include <fstream>
#include <sstream>
#include <string>
#include <string_view>

#include "core/error.hpp"
#include "core/files.hpp"
#include "core/hash.hpp"
#include "dem/simulation.hpp"

namespace auger::dem {

// ------------------------------------------------------------------ field format
namespace {
static_assert(sizeof(Vector3) == 3 * sizeof(double), "Vector3: three packed doubles expected");
static_assert(sizeof(Eigen::Quaterniond) == 4 * sizeof(double),
              "Quaterniond: four packed doubles expected");

constexpr char kMagicKind[6] = {'A', 'U', 'G', 'D', 'E', 'M'};
std::string magic_of(int version) { return fmt::format("AUGDEM{:02d}", version); }

/// The scalar types of the format and their one-letter codes (dem/checkpoint.hpp).
template <class S>
constexpr char type_code();
template <>
constexpr char type_code<double>() {
  return 'd';
}
template <>
constexpr char type_code<std::int64_t>() {
  return 'l';
}
template <>
constexpr char type_code<std::int32_t>() {
  return 'i';
}
template <>
constexpr char type_code<std::uint8_t>() {
  return 'b';
}
template <>
constexpr char type_code<char>() {
  return 'c';
}

/// What the reader expects of one field: its tag, type and element size.
struct FieldShape {
  std::string_view tag;
  char type;
  std::uint32_t element_bytes;
};
template <class S>
FieldShape shape_of(std::string_view tag, int components) {
  return {tag, type_code<S>(), static_cast<std::uint32_t>(components * sizeof(S))};
}

// Every byte after the magic goes into an FNV-1a hash, stored as the file's last 8 bytes: a
// changed, truncated or foreign file is refused instead of restoring a corrupt state.
struct FieldWriter {
  std::ostream& os;
  std::uint64_t hash = kFnv1a64Basis;
  void raw(const void* p, std::size_t n) {
    hash = fnv1a64_update(hash, p, n);
    os.write(static_cast<const char*>(p), static_cast<std::streamsize>(n));
  }
  template <class S>
  void field(std::string_view tag, int components, const S* data, std::uint64_t count) {
    const FieldShape f = shape_of<S>(tag, components);
    const auto length = static_cast<std::uint8_t>(tag.size());
    raw(&length, 1);
    raw(tag.data(), tag.size());
    raw(&f.type, 1);
    raw(&f.element_bytes, sizeof f.element_bytes);
    raw(&count, sizeof count);
    if (count) raw(data, count * f.element_bytes);
  }
  template <class S>
  void array(std::string_view tag, const std::vector<S>& v) {
    field(tag, 1, v.data(), v.size());
  }
  void array(std::string_view tag, const std::vector<Vector3>& v) {
    field(tag, 3, v.empty() ? nullptr : v.front().data(), v.size());
  }
  void array(std::string_view tag, const std::vector<Eigen::Quaterniond>& v) {
    field(tag, 4, v.empty() ? nullptr : v.front().coeffs().data(), v.size());
  }
  template <class S>
  void value(std::string_view tag, const S& x) {
    field(tag, 1, &x, 1);
  }
  void value(std::string_view tag, const Vector3& x) { field(tag, 3, x.data(), 1); }
  void text(std::string_view tag, const std::string& s) { field(tag, 1, s.data(), s.size()); }
  void finish() { os.write(reinterpret_cast<const char*>(&hash), sizeof hash); }
};

/// Reads the fields in the order they were written; each must have the expected tag, type and
/// element size (else InputError naming the file, what was found and what was expected).
struct FieldReader {
  std::istream& is;
  std::string file;
  std::uint64_t remaining = 0;  // bytes left before the stored hash
  std::uint64_t hash = kFnv1a64Basis;
  bool check_hash = true;

  [[noreturn]] void corrupt(const std::string& what) const {
    throw InputError(fmt::format("{}: checkpoint is truncated or corrupt ({})", file, what));
  }
  void raw(void* p, std::uint64_t n) {
    if (n > remaining) corrupt("a field runs past the end of the file");
    is.read(static_cast<char*>(p), static_cast<std::streamsize>(n));
    if (!is) throw InputError(file + ": checkpoint is truncated or unreadable");
    remaining -= n;
    if (check_hash) hash = fnv1a64_update(hash, p, n);
  }
  /// The next field's header, as stored.
  CheckpointField header() {
    CheckpointField f;
    f.offset = static_cast<std::uint64_t>(is.tellg());
    std::uint8_t length = 0;
    raw(&length, 1);
    f.tag.resize(length);
    raw(f.tag.data(), length);
    raw(&f.type, 1);
    raw(&f.element_bytes, sizeof f.element_bytes);
    raw(&f.count, sizeof f.count);
    if (f.element_bytes == 0 || f.count > remaining / f.element_bytes)
      corrupt(fmt::format("field '{}' of {} elements of {} bytes runs past the end of the file",
                          printable(f.tag), f.count, f.element_bytes));
    return f;
  }
  static std::string printable(const std::string& s) {
    std::string out;
    for (const char c : s)
      out += c >= 0x20 && c < 0x7f ? std::string(1, c)
                                   : fmt::format("\\x{:02x}", static_cast<unsigned char>(c));
    return out;
  }
  /// The header of the next field, checked against `want`; returns its element count.
  std::uint64_t expect(const FieldShape& want) {
    const CheckpointField f = header();
    if (f.tag != want.tag)
      throw InputError(fmt::format(
          "{}: checkpoint field '{}' found where '{}' was expected (a changed layout or a corrupt "
          "file)",
          file, printable(f.tag), want.tag));
    if (f.type != want.type || f.element_bytes != want.element_bytes)
      throw InputError(fmt::format(
          "{}: checkpoint field '{}' holds elements of type '{}' and {} bytes: expected type '{}' "
          "and {} bytes",
          file, want.tag, printable(std::string(1, f.type)), f.element_bytes, want.type,
          want.element_bytes));
    return f.count;
  }
  /// `n` values of type S (the elements of a field whose header was checked).
  template <class S>
  void scalars(S* data, std::uint64_t n) {
    if (n) raw(data, n * sizeof(S));
  }
  template <class S>
  void array(std::string_view tag, std::vector<S>& v) {
    v.resize(expect(shape_of<S>(tag, 1)));
    scalars(v.data(), v.size());
  }
  void array(std::string_view tag, std::vector<Vector3>& v) {
    v.resize(expect(shape_of<double>(tag, 3)));
    if (!v.empty()) scalars(v.front().data(), 3 * v.size());
  }
  void array(std::string_view tag, std::vector<Eigen::Quaterniond>& v) {
    v.resize(expect(shape_of<double>(tag, 4)));
    if (!v.empty()) scalars(v.front().coeffs().data(), 4 * v.size());
  }
  /// An array that must have `n` elements (one per plane, per triangle, ...).
  template <class T>
  void array(std::string_view tag, std::vector<T>& v, std::size_t n) {
    array(tag, v);
    if (v.size() != n)
      throw InputError(fmt::format("{}: checkpoint field '{}' holds {} elements: expected {}", file,
                                   tag, v.size(), n));
  }
  template <class S>
  void value(std::string_view tag, S& x) {
    one(tag, expect(shape_of<S>(tag, 1)));
    scalars(&x, 1);
  }
  void value(std::string_view tag, Vector3& x) {
    one(tag, expect(shape_of<double>(tag, 3)));
    scalars(x.data(), 3);
  }
  void one(std::string_view tag, std::uint64_t count) const {
    if (count != 1)
      throw InputError(
          fmt::format("{}: checkpoint field '{}' holds {} elements: expected 1", file, tag, count));
  }
  void text(std::string_view tag, std::string& s) {
    s.resize(expect(shape_of<char>(tag, 1)));
    scalars(s.data(), s.size());
  }
  /// The stored hash must match what was read, and nothing may follow it.
  void finish() {
    std::uint64_t stored = 0;
    is.read(reinterpret_cast<char*>(&stored), sizeof stored);
    if (!is || remaining != 0 || stored != hash || is.peek() != std::char_traits<char>::eof())
      throw InputError(file + ": checkpoint is corrupt (its checksum does not match its contents)");
  }
};

/// Opens a checkpoint and checks its magic: InputError for a foreign file or another version.
FieldReader open_checkpoint(std::ifstream& is, const std::filesystem::path& path) {
  if (!is) throw InputError(path.string() + ": cannot open checkpoint");
  std::error_code size_ec;
  const auto file_bytes = std::filesystem::file_size(path, size_ec);
  char magic[8] = {};
  is.read(magic, sizeof magic);
  const std::string expected = magic_of(kCheckpointVersion);
  if (!is || size_ec || std::memcmp(magic, kMagicKind, sizeof kMagicKind) != 0 ||
      file_bytes < sizeof magic + 8)
    throw InputError(fmt::format(
        "{}: not an auger DEM checkpoint (it starts with '{}': expected '{}')", path.string(),
        FieldReader::printable(std::string(magic, static_cast<std::size_t>(is.gcount()))),
        expected));
  if (std::memcmp(magic, expected.data(), sizeof magic) != 0)
    throw InputError(fmt::format(
        "{}: checkpoint format version {} ('{}'): expected version {:02d} ('{}'); it was written "
        "by another auger version: rerun from the start",
        path.string(), FieldReader::printable(std::string(magic + 6, 2)),
        FieldReader::printable(std::string(magic, sizeof magic)), kCheckpointVersion, expected));
  return FieldReader{is, path.string(), file_bytes - sizeof magic - 8};
}

/// Contact histories column by column: "<prefix>.xi", ".roll_rad", ".contact_radius_m",
/// ".max_overlap_m", ".touching".
void write_history(FieldWriter& w, const std::string& prefix,
                   const std::vector<ContactHistory>& h) {
  std::vector<Vector3> xi, roll;
  std::vector<double> a, dmax;
  std::vector<std::uint8_t> touching;
  for (const ContactHistory& c : h) {
    xi.push_back(c.xi);
    roll.push_back(c.roll_rad);
    a.push_back(c.contact_radius_m);
    dmax.push_back(c.max_overlap_m);
    touching.push_back(c.touching ? 1 : 0);
  }
  w.array(prefix + ".xi", xi);
  w.array(prefix + ".roll_rad", roll);
  w.array(prefix + ".contact_radius_m", a);
  w.array(prefix + ".max_overlap_m", dmax);
  w.array(prefix + ".touching", touching);
}

std::vector<ContactHistory> read_history(FieldReader& r, const std::string& prefix) {
  std::vector<Vector3> xi, roll;
  std::vector<double> a, dmax;
  std::vector<std::uint8_t> touching;
  r.array(prefix + ".xi", xi);
  const std::size_t n = xi.size();
  r.array(prefix + ".roll_rad", roll, n);
  r.array(prefix + ".contact_radius_m", a, n);
  r.array(prefix + ".max_overlap_m", dmax, n);
  r.array(prefix + ".touching", touching, n);
  std::vector<ContactHistory> h(n);
  for (std::size_t k = 0; k < n; ++k) {
    h[k].xi = xi[k];
    h[k].roll_rad = roll[k];
    h[k].contact_radius_m = a[k];
    h[k].max_overlap_m = dmax[k];
    h[k].touching = touching[k] != 0;
  }
  return h;
}

/// The bonds column by column.
void write_bonds(FieldWriter& w, const std::vector<Bond>& bonds) {
  std::vector<std::int64_t> ids, broken;  // ids: id_i, id_j of each bond
  std::vector<Vector3> shear, bend, normal;
  std::vector<double> fn, mt, z, ratio;
  std::vector<double> scale, peak;
  std::vector<std::int32_t> heals, breaks;
  std::vector<std::uint8_t> intact, bed;
  for (const Bond& b : bonds) {
    scale.push_back(b.strength_scale);
    peak.push_back(b.state.peak_ratio);
    heals.push_back(b.heals);
    breaks.push_back(b.breaks);
    bed.push_back(b.bed ? 1 : 0);
    ids.push_back(b.id_i);
    ids.push_back(b.id_j);
    shear.push_back(b.state.shear_force);
    bend.push_back(b.state.bend_moment);
    normal.push_back(b.state.normal);
    fn.push_back(b.state.normal_force_n);
    mt.push_back(b.state.twist_moment_nm);
    intact.push_back(b.state.intact ? 1 : 0);
    z.push_back(b.formed_z_m);
    ratio.push_back(b.stress_ratio);
    broken.push_back(b.broken_step);
  }
  w.array("bonds.ids", ids);
  w.array("bonds.shear_force", shear);
  w.array("bonds.bend_moment", bend);
  w.array("bonds.normal", normal);
  w.array("bonds.normal_force_n", fn);
  w.array("bonds.twist_moment_nm", mt);
  w.array("bonds.intact", intact);
  w.array("bonds.formed_z_m", z);
  w.array("bonds.stress_ratio", ratio);
  w.array("bonds.broken_step", broken);
  w.array("bonds.strength_scale", scale);
  w.array("bonds.peak_ratio", peak);
  w.array("bonds.heals", heals);
  w.array("bonds.breaks", breaks);
  w.array("bonds.bed", bed);
}

/// The healing state: the pairs pressed since a time, the count of heals, the next check.
void write_healing(FieldWriter& w, const std::vector<HealCandidate>& pending,
                   std::int64_t heals_total, double next_check_s) {
  std::vector<std::int64_t> ids;
  std::vector<double> since;
  for (const HealCandidate& c : pending) {
    ids.push_back(c.id_i);
    ids.push_back(c.id_j);
    since.push_back(c.since_s);
  }
  w.array("healing.ids", ids);
  w.array("healing.since_s", since);
  w.value("healing.heals_total", heals_total);
  w.value("healing.next_check_s", next_check_s);
}

std::vector<Bond> read_bonds(FieldReader& r) {
  std::vector<std::int64_t> ids, broken;
  std::vector<Vector3> shear, bend, normal;
  std::vector<double> fn, mt, z, ratio;
  std::vector<double> scale, peak;
  std::vector<std::int32_t> heals, breaks;
  std::vector<std::uint8_t> intact, bed;
  r.array("bonds.ids", ids);
  const std::size_t n = ids.size() / 2;
  if (ids.size() != 2 * n) r.corrupt("an odd number of bond ids");
  r.array("bonds.shear_force", shear, n);
  r.array("bonds.bend_moment", bend, n);
  r.array("bonds.normal", normal, n);
  r.array("bonds.normal_force_n", fn, n);
  r.array("bonds.twist_moment_nm", mt, n);
  r.array("bonds.intact", intact, n);
  r.array("bonds.formed_z_m", z, n);
  r.array("bonds.stress_ratio", ratio, n);
  r.array("bonds.broken_step", broken, n);
  r.array("bonds.strength_scale", scale, n);
  r.array("bonds.peak_ratio", peak, n);
  r.array("bonds.heals", heals, n);
  r.array("bonds.breaks", breaks, n);
  r.array("bonds.bed", bed, n);
  std::vector<Bond> out(n);
  for (std::size_t k = 0; k < n; ++k) {
    Bond& b = out[k];
    b.id_i = ids[2 * k];
    b.id_j = ids[2 * k + 1];
    b.state.shear_force = shear[k];
    b.state.bend_moment = bend[k];
    b.state.normal = normal[k];
    b.state.normal_force_n = fn[k];
    b.state.twist_moment_nm = mt[k];
    b.state.intact = intact[k] != 0;
    b.formed_z_m = z[k];
    b.stress_ratio = ratio[k];
    b.broken_step = broken[k];
    b.strength_scale = scale[k];
    b.state.peak_ratio = peak[k];
    b.heals = heals[k];
    b.breaks = breaks[k];
    b.bed = bed[k] != 0;
  }
  return out;
}

std::vector<HealCandidate> read_healing(FieldReader& r, std::int64_t& heals_total,
                                        double& next_check_s) {
  std::vector<std::int64_t> ids;
  std::vector<double> since;
  r.array("healing.ids", ids);
  const std::size_t n = ids.size() / 2;
  if (ids.size() != 2 * n) r.corrupt("an odd number of healing pair ids");
  r.array("healing.since_s", since, n);
  r.value("healing.heals_total", heals_total);
  r.value("healing.next_check_s", next_check_s);
  std::vector<HealCandidate> out(n);
  for (std::size_t k = 0; k < n; ++k) out[k] = {ids[2 * k], ids[2 * k + 1], since[k]};
  return out;
}
}  // namespace

std::vector<CheckpointField> checkpoint_fields(const std::filesystem::path& path) {
  std::ifstream is(path, std::ios::binary);
  FieldReader r = open_checkpoint(is, path);
  r.check_hash = false;
  std::vector<CheckpointField> out;
  while (r.remaining > 0) {
    out.push_back(r.header());
    const std::uint64_t bytes = out.back().count * out.back().element_bytes;
    is.seekg(static_cast<std::streamoff>(bytes), std::ios::cur);
    r.remaining -= bytes;
  }
  return out;
}

// ------------------------------------------------------------------ checkpoint
void Simulation::save_checkpoint(const std::filesystem::path& path) const {
  write_atomically(path, [&](const std::filesystem::path& tmp) {
    std::ofstream os(tmp, std::ios::binary);
    if (!os) throw RunError("cannot write checkpoint " + tmp.string());
    FieldWriter w{os};
    const std::string magic = magic_of(kCheckpointVersion);
    os.write(magic.data(), static_cast<std::streamsize>(magic.size()));
    w.value("time_s", time_s_);
    w.value("step", step_);
    // The set-up the state belongs to (rebuilt from the config by the caller).
    w.value("setup.planes", static_cast<std::int64_t>(planes_.size()));
    w.value("setup.cylinders", static_cast<std::int64_t>(cylinders_.size()));
    w.value("setup.meshes", static_cast<std::int64_t>(meshes_.size()));
    w.array("spheres.x", s_.x);
    w.array("spheres.v", s_.v);
    w.array("spheres.omega", s_.omega);
    w.array("spheres.f", s_.f);
    w.array("spheres.torque", s_.torque);
    w.array("spheres.radius", s_.radius);
    w.array("spheres.mass", s_.mass);
    w.array("spheres.inv_inertia", s_.inv_inertia);
    w.array("spheres.material", s_.material);
    w.array("spheres.clump", s_.clump);
    w.array("spheres.body_offset", s_.body_offset);
    w.array("spheres.id", s_.id);
    w.array("clumps.x", c_.x);
    w.array("clumps.v", c_.v);
    w.array("clumps.q", c_.q);
    w.array("clumps.angular_momentum", c_.angular_momentum);
    w.array("clumps.inertia", c_.inertia);
    w.array("clumps.mass", c_.mass);
    w.array("clumps.template_id", c_.template_id);
    w.array("clumps.f", c_.f);
    w.array("clumps.torque", c_.torque);
    // Templates added at run time (scaled factory clumps) are part of the state.
    w.value("templates", static_cast<std::int64_t>(templates_.size()));
    for (const auto& t : templates_) {
      w.text("template.name", t.name);
      w.array("template.centres", t.centres);
      w.array("template.radii", t.radii);
    }
    w.array("neighbors.offsets", list_.offsets);
    w.array("neighbors.partner", list_.partner);
    write_history(w, "neighbors.history", list_.history);
    w.array("neighbors.x_ref", x_ref_);
    w.value("neighbors.valid", static_cast<std::uint8_t>(list_valid_));
    w.value("neighbors.last_sort_step", last_sort_step_);
    w.value("neighbors.rebuilds", rebuilds_);
    w.value("max_radius_m", max_radius_m_);
    // Plane and cylinder history in the dense layout (a fresh history for every (sphere, wall)
    // without an entry): planes [i * planes + p], cylinders [i * cylinders + c].
    write_history(w, "planes.history", dense_wall_history(false));
    write_history(w, "cylinders.history", dense_wall_history(true));
    // Mesh contacts: the count per sphere, then the contacts of all spheres in sphere order.
    std::vector<std::int64_t> per_sphere;
    std::vector<std::int32_t> mesh, triangle;
    std::vector<Vector3> point_ref, force, point_world;
    std::vector<double> fn, vt;
    std::vector<ContactHistory> history;
    for (const auto& l : mesh_history_) {
      per_sphere.push_back(static_cast<std::int64_t>(l.size()));
      for (const MeshContact& mc : l) {
        mesh.push_back(mc.mesh);
        triangle.push_back(mc.triangle);
        point_ref.push_back(mc.point_ref);
        history.push_back(mc.history);
        force.push_back(mc.force_on_sphere);
        point_world.push_back(mc.point_world);
        fn.push_back(mc.normal_force_n);
        vt.push_back(mc.sliding_speed_m_s);
      }
    }
    w.array("mesh_contacts.per_sphere", per_sphere);
    w.array("mesh_contacts.mesh", mesh);
    w.array("mesh_contacts.triangle", triangle);
    w.array("mesh_contacts.point_ref", point_ref);
    write_history(w, "mesh_contacts.history", history);
    w.array("mesh_contacts.force_on_sphere", force);
    w.array("mesh_contacts.point_world", point_world);
    w.array("mesh_contacts.normal_force_n", fn);
    w.array("mesh_contacts.sliding_speed_m_s", vt);
    for (const auto& m : meshes_) {
      w.array("mesh.normal_impulse_ns", m.normal_impulse_ns);
      w.array("mesh.tangential_impulse_ns", m.tangential_impulse_ns);
      w.array("mesh.sliding_distance_m", m.sliding_distance_m);
      w.array("mesh.wear_volume_m3", m.wear_volume_m3);
      w.array("mesh.load_n", m.load_n);
      w.value("mesh.force_n", m.force_n);
      w.value("mesh.torque_nm", m.torque_nm);
    }
    for (const auto& p : planes_) w.value("plane.force_n", p.force_n);
    for (const auto& c : cylinders_) {
      w.value("cylinder.force_n", c.force_n);
      w.value("cylinder.torque_nm", c.torque_nm);
    }
    std::ostringstream rng;
    rng << rng_;
    w.text("factory.rng", rng.str());
    w.value("factory.inserted", inserted_);
    write_bonds(w, bonds_);
    write_healing(w, heal_pending_, heals_total_, next_heal_check_s_);
    w.finish();
    os.flush();
    if (!os) throw RunError("writing checkpoint " + tmp.string() + " failed");
  });
}

void Simulation::load_checkpoint(const std::filesystem::path& path) {
  std::ifstream is(path, std::ios::binary);
  FieldReader r = open_checkpoint(is, path);
  r.value("time_s", time_s_);
  r.value("step", step_);
  std::int64_t np = 0, nc = 0, nm = 0;
  r.value("setup.planes", np);
  r.value("setup.cylinders", nc);
  r.value("setup.meshes", nm);
  if (np != static_cast<std::int64_t>(planes_.size()) ||
      nm != static_cast<std::int64_t>(meshes_.size()) ||
      nc != static_cast<std::int64_t>(cylinders_.size()))
    throw InputError(fmt::format(
        "{}: checkpoint has {} planes, {} cylinders and {} meshes, the set-up {}, {} and {}",
        path.string(), np, nc, nm, planes_.size(), cylinders_.size(), meshes_.size()));
  r.array("spheres.x", s_.x);
  const std::size_t n = s_.x.size();
  r.array("spheres.v", s_.v, n);
  r.array("spheres.omega", s_.omega, n);
  r.array("spheres.f", s_.f, n);
  r.array("spheres.torque", s_.torque, n);
  r.array("spheres.radius", s_.radius, n);
  r.array("spheres.mass", s_.mass, n);
  r.array("spheres.inv_inertia", s_.inv_inertia, n);
  r.array("spheres.material", s_.material, n);
  r.array("spheres.clump", s_.clump, n);
  r.array("spheres.body_offset", s_.body_offset, n);
  r.array("spheres.id", s_.id, n);
  r.array("clumps.x", c_.x);
  const std::size_t ncl = c_.x.size();
  r.array("clumps.v", c_.v, ncl);
  r.array("clumps.q", c_.q, ncl);
  r.array("clumps.angular_momentum", c_.angular_momentum, ncl);
  r.array("clumps.inertia", c_.inertia, ncl);
  r.array("clumps.mass", c_.mass, ncl);
  r.array("clumps.template_id", c_.template_id, ncl);
  r.array("clumps.f", c_.f, ncl);
  r.array("clumps.torque", c_.torque, ncl);
  std::int64_t nt = 0;
  r.value("templates", nt);
  if (nt < 0 || static_cast<std::uint64_t>(nt) > r.remaining) r.corrupt("template count");
  templates_.clear();
  template_props_.clear();
  for (std::int64_t k = 0; k < nt; ++k) {
    ClumpTemplate t;
    r.text("template.name", t.name);
    r.array("template.centres", t.centres);
    r.array("template.radii", t.radii, t.centres.size());
    add_clump_template(t);
  }
  r.array("neighbors.offsets", list_.offsets);
  r.array("neighbors.partner", list_.partner);
  list_.history = read_history(r, "neighbors.history");
  if (list_.history.size() != list_.partner.size())
    throw InputError(path.string() +
                     ": checkpoint is corrupt (neighbour history of the wrong size)");
  list_.sync_touching();
  r.array("neighbors.x_ref", x_ref_);
  std::uint8_t valid = 0;
  r.value("neighbors.valid", valid);
  r.value("neighbors.last_sort_step", last_sort_step_);
  r.value("neighbors.rebuilds", rebuilds_);
  r.value("max_radius_m", max_radius_m_);
  const std::vector<ContactHistory> plane_history = read_history(r, "planes.history");
  const std::vector<ContactHistory> cylinder_history = read_history(r, "cylinders.history");
  if (plane_history.size() != n * planes_.size() ||
      cylinder_history.size() != n * cylinders_.size())
    throw InputError(path.string() + ": checkpoint is corrupt (wall history of the wrong size)");
  set_wall_history(plane_history, cylinder_history);
  std::vector<std::int64_t> per_sphere;
  r.array("mesh_contacts.per_sphere", per_sphere, n);
  std::vector<std::int32_t> mesh, triangle;
  r.array("mesh_contacts.mesh", mesh);
  const std::size_t nmc = mesh.size();
  std::vector<Vector3> point_ref, force, point_world;
  std::vector<double> fn, vt;
  r.array("mesh_contacts.triangle", triangle, nmc);
  r.array("mesh_contacts.point_ref", point_ref, nmc);
  const std::vector<ContactHistory> history = read_history(r, "mesh_contacts.history");
  if (history.size() != nmc) r.corrupt("mesh contact history of the wrong size");
  r.array("mesh_contacts.force_on_sphere", force, nmc);
  r.array("mesh_contacts.point_world", point_world, nmc);
  r.array("mesh_contacts.normal_force_n", fn, nmc);
  r.array("mesh_contacts.sliding_speed_m_s", vt, nmc);
  mesh_history_.assign(n, {});
  std::size_t next = 0;
  for (std::size_t i = 0; i < n; ++i) {
    if (per_sphere[i] < 0 || static_cast<std::uint64_t>(per_sphere[i]) > nmc - next)
      r.corrupt("mesh contact counts");
    for (std::int64_t k = 0; k < per_sphere[i]; ++k, ++next) {
      if (mesh[next] < 0 || mesh[next] >= nm || triangle[next] < 0 ||
          static_cast<std::size_t>(triangle[next]) >=
              meshes_[static_cast<std::size_t>(mesh[next])].mesh.triangles.size())
        r.corrupt("a mesh contact of an unknown mesh or triangle");
      mesh_history_[i].push_back({mesh[next], triangle[next], point_ref[next], history[next],
                                  force[next], point_world[next], fn[next], vt[next]});
    }
  }
  if (next != nmc) r.corrupt("mesh contact counts");
  for (auto& m : meshes_) {
    const std::size_t nt_m = m.mesh.triangles.size();
    r.array("mesh.normal_impulse_ns", m.normal_impulse_ns, nt_m);
    r.array("mesh.tangential_impulse_ns", m.tangential_impulse_ns, nt_m);
    r.array("mesh.sliding_distance_m", m.sliding_distance_m, nt_m);
    r.array("mesh.wear_volume_m3", m.wear_volume_m3, nt_m);
    r.array("mesh.load_n", m.load_n, nt_m);
    r.value("mesh.force_n", m.force_n);
    r.value("mesh.torque_nm", m.torque_nm);
  }
  for (auto& p : planes_) r.value("plane.force_n", p.force_n);
  for (auto& c : cylinders_) {
    r.value("cylinder.force_n", c.force_n);
    r.value("cylinder.torque_nm", c.torque_nm);
  }
  std::string rng;
  r.text("factory.rng", rng);
  std::istringstream rs(rng);
  rs >> rng_;
  r.value("factory.inserted", inserted_);
  std::vector<Bond> bonds = read_bonds(r);
  std::int64_t heals_total = 0;
  double next_heal_check_s = 0;
  std::vector<HealCandidate> pending = read_healing(r, heals_total, next_heal_check_s);
  r.finish();
  for (const Bond& b : bonds)
    if (b.id_i < 0 || b.id_j <= b.id_i || b.id_j >= static_cast<std::int64_t>(n))
      throw InputError(fmt::format(
          "{}: checkpoint is corrupt (a bond between sphere ids {} and {} of {} spheres)",
          path.string(), b.id_i, b.id_j, n));
  if (!bonds.empty()) {  // the bonds find their spheres by id: the ids must be 0..n-1, each once
    std::vector<char> seen(n, 0);
    for (const std::int64_t id : s_.id) {
      if (id < 0 || id >= static_cast<std::int64_t>(n) || seen[static_cast<std::size_t>(id)])
        throw InputError(fmt::format("{}: checkpoint is corrupt (sphere id {} of {} spheres)",
                                     path.string(), id, n));
      seen[static_cast<std::size_t>(id)] = 1;
    }
  }
  bonds_ = std::move(bonds);
  bond_index_valid_ = false;
  heal_pending_ = std::move(pending);
  heals_total_ = heals_total;
  next_heal_check_s_ = next_heal_check_s;
  update_pair_range();  // recomputes the ranges for the restored largest radius
  list_valid_ = valid != 0;
  near_valid_ = false;
  clump_index_valid_ = false;
  member_arm_valid_ = false;
}

void Simulation::write_bed_csv(const std::filesystem::path& path) const {
  std::string text = "x,y,z,radius,clump\n";
  for (std::size_t i = 0; i < s_.size(); ++i)
    text += fmt::format("{:.17g},{:.17g},{:.17g},{:.17g},{}\n", s_.x[i].x(), s_.x[i].y(),
                        s_.x[i].z(), s_.radius[i], s_.clump[i]);
  write_file_atomic(path, text);
}

}  // namespace auger::dem
