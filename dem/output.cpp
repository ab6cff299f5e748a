#include "dem/output.hpp"

#include <fmt/format.h>

#include "core/files.hpp"
#include "io/hdf5.hpp"
#include "io/vtk.hpp"

namespace auger::dem {

RunOutput::RunOutput(const RunSettings& run, std::filesystem::path out_dir, std::uint64_t seed,
                     const Simulation& sim)
    : dir_(std::move(out_dir)) {
  snapshot_interval_s_ = run.output.snapshot_interval_s;
  series_interval_s_ = run.output.series_interval_s;
  checkpoint_interval_ = run.dem.checkpoint_interval_steps;
  ensure_directory(dir_);
  if (run.output.hdf5) {
    h5_ = std::make_unique<io::H5Results>(dir_ / "results.h5", run.config_toml, seed);
    std::vector<std::string> cols{"t_s", "translational_kinetic_j", "rotational_kinetic_j",
                                  "potential_j"};
    for (const auto& m : sim.meshes())
      for (const char* c : {"fx_n", "fy_n", "fz_n", "tx_nm", "ty_nm", "tz_nm"})
        cols.push_back(m.name + "_" + c);
    for (const auto& p : sim.planes()) cols.push_back(p.name + "_normal_force_n");
    for (const auto& c : sim.cylinders())
      for (const char* k : {"fx_n", "fy_n", "fz_n", "tx_nm", "ty_nm", "tz_nm"})
        cols.push_back(c.name + "_" + k);
    h5_->define_series("series", cols);
  }
  if (run.output.paraview) {
    ensure_directory(dir_ / "particles");
    particles_pvd_ = std::make_unique<io::PvdSeries>(dir_ / "particles.pvd");
    if (!sim.meshes().empty()) ensure_directory(dir_ / "meshes");
    for (const auto& m : sim.meshes())
      mesh_pvd_.push_back(std::make_unique<io::PvdSeries>(dir_ / (m.name + ".pvd")));
    last_impulse_ns_.resize(sim.meshes().size());
    last_snapshot_s_ = sim.time_s();
  }
}

RunOutput::~RunOutput() = default;

void RunOutput::after_step(const Simulation& sim) {
  const double t = sim.time_s();
  if (t + 1e-12 >= next_sample_s_) {
    sample(sim);
    next_sample_s_ += series_interval_s_;
  }
  if (t + 1e-12 >= next_snapshot_s_) {
    snapshot(sim);
    next_snapshot_s_ += snapshot_interval_s_;
  }
  if (checkpoint_interval_ > 0 && sim.step_count() % checkpoint_interval_ == 0)
    sim.save_checkpoint(dir_ / "checkpoint.bin");
}

void RunOutput::sample(const Simulation& sim) {
  if (!h5_) return;
  const SystemEnergy e = sim.energy();
  std::vector<double> row{sim.time_s(), e.translational_j, e.rotational_j, e.potential_j};
  for (const auto& m : sim.meshes()) {
    for (int a = 0; a < 3; ++a) row.push_back(m.force_n[a]);
    for (int a = 0; a < 3; ++a) row.push_back(m.torque_nm[a]);
  }
  for (const auto& p : sim.planes()) row.push_back(p.force_n.dot(p.normal));
  for (const auto& c : sim.cylinders()) {
    for (int a = 0; a < 3; ++a) row.push_back(c.force_n[a]);
    for (int a = 0; a < 3; ++a) row.push_back(c.torque_nm[a]);
  }
  h5_->append_row("series", row);
}

void RunOutput::snapshot(const Simulation& sim) {
  if (!h5_ && !particles_pvd_) return;
  const SphereArrays& s = sim.spheres();
  io::PointCloud pc;
  pc.xyz.reserve(3 * s.size());
  io::Field radius{"radius", 1, {}}, velocity{"velocity", 3, {}}, clump{"clump_id", 1, {}},
      contacts{"contact_count", 1, {}}, id{"id", 1, {}};
  const auto counts = sim.contact_counts();
  for (std::size_t i = 0; i < s.size(); ++i) {
    for (int a = 0; a < 3; ++a) {
      pc.xyz.push_back(s.x[i][a]);
      velocity.values.push_back(s.v[i][a]);
    }
    radius.values.push_back(s.radius[i]);
    clump.values.push_back(s.clump[i]);
    contacts.values.push_back(counts[i]);
    id.values.push_back(static_cast<double>(s.id[i]));
  }
  pc.fields = {radius, velocity, clump, contacts, id};
  if (!sim.bonds().empty()) {
    // Bonded bed (dem/BONDS.md): intact bonds per sphere and the largest σ/σ̄c or τ/τ̄c of them.
    const auto bonds = sim.intact_bond_counts();
    const auto ratio = sim.bond_stress_ratios();
    io::Field intact{"intact_bonds", 1, {bonds.begin(), bonds.end()}},
        stress{"bond_stress_ratio", 1, ratio};
    pc.fields.push_back(std::move(intact));
    pc.fields.push_back(std::move(stress));
  }
  if (h5_) h5_->write_snapshot(snapshots_, sim.time_s(), pc);
  if (particles_pvd_) {
    const std::string rel = fmt::format("particles/p_{:06d}.vtp", snapshots_);
    io::write_vtp_points(dir_ / rel, pc);
    particles_pvd_->add(sim.time_s(), rel);
  }
  for (std::size_t m = 0; m < sim.meshes().size() && particles_pvd_; ++m) {
    const MeshWall& mw = sim.meshes()[m];
    io::SurfaceMesh sm;
    const Eigen::Matrix3d r = mw.motion.rotation(sim.time_s());
    const Vector3 p_world = mw.motion.axis_point(sim.time_s());
    for (const auto& v : mw.mesh.vertices) {
      const Vector3 w = r * (v - mw.motion.axis_point_m) + p_world;
      for (int a = 0; a < 3; ++a) sm.xyz.push_back(w[a]);
    }
    for (const auto& t : mw.mesh.triangles)
      for (int k = 0; k < 3; ++k) sm.triangles.push_back(t[k]);
    io::Field load{"load_n", 3, {}}, fn{"normal_impulse_ns", 1, mw.normal_impulse_ns},
        ft{"tangential_impulse_ns", 1, mw.tangential_impulse_ns},
        slide{"sliding_distance_m", 1, mw.sliding_distance_m}, wear{"wear_depth_m", 1, {}},
        wear_v{"wear_volume_m3", 1, mw.wear_volume_m3}, pressure{"pressure_pa", 1, {}};
    // pressure_pa: mean normal pressure since the previous snapshot, ΔΣ F_n Δt / (Δt_snapshot A).
    std::vector<double>& prev = last_impulse_ns_[m];
    prev.resize(mw.normal_impulse_ns.size(), 0.0);
    const double window = sim.time_s() - last_snapshot_s_;
    for (std::size_t t = 0; t < mw.mesh.triangles.size(); ++t) {
      const double area = mw.triangle_area_m2(static_cast<int>(t));
      for (int a = 0; a < 3; ++a) load.values.push_back(mw.load_n[t][a]);
      wear.values.push_back(mw.wear_volume_m3[t] / area);  // depth = Q / A
      pressure.values.push_back(window > 0 ? (mw.normal_impulse_ns[t] - prev[t]) / (window * area)
                                           : 0.0);
      prev[t] = mw.normal_impulse_ns[t];
    }
    sm.cell_fields = {load, fn, ft, slide, wear, wear_v, pressure};
    const std::string rel = fmt::format("meshes/{}_{:06d}.vtp", mw.name, snapshots_);
    io::write_vtp_mesh(dir_ / rel, sm);
    mesh_pvd_[m]->add(sim.time_s(), rel);
  }
  last_snapshot_s_ = sim.time_s();
  ++snapshots_;
}

void RunOutput::finish(const Simulation& sim) {
  snapshot(sim);
  if (h5_) {
    for (const auto& m : sim.meshes()) {
      h5_->write_array("meshes/" + m.name + "/normal_impulse_ns", m.normal_impulse_ns);
      h5_->write_array("meshes/" + m.name + "/tangential_impulse_ns", m.tangential_impulse_ns);
      h5_->write_array("meshes/" + m.name + "/sliding_distance_m", m.sliding_distance_m);
      h5_->write_array("meshes/" + m.name + "/wear_volume_m3", m.wear_volume_m3);
    }
    h5_->set_attribute("steps", static_cast<double>(sim.step_count()));
    h5_->set_attribute("time_s", sim.time_s());
    h5_->close();
    h5_.reset();
  }
  sim.save_checkpoint(dir_ / "checkpoint.bin");
}

}  // namespace auger::dem
