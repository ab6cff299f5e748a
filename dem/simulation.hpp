#pragma once
// The DEM engine: spheres and rigid clumps, walls, a particle factory, velocity Verlet, the
// neighbour list, the instability guard, checkpoints. A scenario (bed, impact, repose, drill,
// cone) is a small composition: set up materials, walls and particles, add per-step hooks, run.
// The implementation is split by responsibility: dem/simulation.cpp (the step) lists the files.
#include <cstdint>
#include <filesystem>
#include <functional>
#include <memory>
#include <random>
#include <string>
#include <vector>

#include "dem/bond.hpp"
#include "dem/contact.hpp"
#include "dem/materials.hpp"
#include "dem/neighbor_list.hpp"
#include "dem/pair_lanes.hpp"
#include "dem/particles.hpp"
#include "dem/walls.hpp"

namespace auger::dem {

struct SimulationSettings {
  double time_step_s = 1e-5;
  Vector3 gravity_m_s2 = Vector3(0, 0, -9.81);
  double skin_m = 0.0008;          // neighbour-list skin; rebuilt when a sphere moved skin/2
  int sort_interval_steps = 1000;  // re-sort spheres by cell at the first rebuild after this
  // Sphere-sphere contacts in SIMD lanes (dem/pair_lanes.hpp); false: the scalar law per
  // contact. The results are the same bits either way (a switch for cross-checks and benchmarks).
  bool contact_lanes = true;
  // Instability guard: a sphere outside this box, a non-finite value or a speed above the limit
  // stops the run with a RunError naming the step, the sphere and the cause.
  Vector3 domain_lo_m = Vector3::Constant(-1e3), domain_hi_m = Vector3::Constant(1e3);
  double max_speed_m_s = 100.0;
  double wear_coefficient_1_pa = 0;  // Archard W = K / H, m²/N
};

/// Random non-overlapping insertion into a box or a vertical cylinder at a rate.
struct FactorySettings {
  enum class Region { box, cylinder } region = Region::box;
  Vector3 box_lo_m = Vector3::Zero(), box_hi_m = Vector3::Zero();
  Vector3 cylinder_centre_m = Vector3::Zero();  // bottom centre
  double cylinder_radius_m = 0, cylinder_height_m = 0;
  double rate_per_s = 0;   // bodies per second
  std::int64_t count = 0;  // bodies to insert in total
  double start_s = 0;
  double radius_min_m = 0, radius_max_m = 0;  // sphere radius, uniform in [min, max]
  std::vector<int>
      templates;  // clump templates to mix (index into the simulation's), empty: spheres
  std::vector<double> template_weights;
  int material = 0;
  Vector3 velocity_m_s = Vector3::Zero();
  int max_attempts_per_body = 200;
};

/// Energies and momenta of the particle system (J, kg m/s).
struct SystemEnergy {
  double translational_j = 0, rotational_j = 0, potential_j = 0;
  Vector3 momentum = Vector3::Zero();
  Vector3 angular_momentum = Vector3::Zero();  // about the origin
  double kinetic_j() const { return translational_j + rotational_j; }
};

/// A parallel bond of the engine (dem/bond.hpp, dem/BONDS.md) between two spheres, keyed by their
/// stable ids (SphereArrays::id, id_i < id_j), so it follows the re-sorts of the spheres. Loads of
/// the state act on sphere id_i; id_j gets the opposite.
struct Bond {
  std::int64_t id_i = 0, id_j = 0;
  BondState state;
  double formed_z_m = 0;  // height of the bond point when the bond formed, m
  double stress_ratio = 0;  // max(σ_max/σ̄c, τ_max/τ̄c) at the last update (≥ 1 in the step it broke)
  std::int64_t broken_step = -1;  // step in which it last broke (−1: never broken)
  double strength_scale =
      1;  // its strengths over σ̄c, τ̄c: 1 for bed bonds, the healing ratio once healed
  std::int32_t heals = 0;   // times the pair has healed (BondHealing)
  std::int32_t breaks = 0;  // times it has broken
  bool bed = true;          // formed with the bed (form_bonds); false: first formed by healing
};

/// Healing of the soil's cohesion under pressure (dem/BONDS.md "Healing"): a pair of spheres
/// without an intact bond whose contact stress F_H/(π R̄²) (the Hertz force of its overlap over the
/// bond's section) stays at or above `pressure_pa` at every check over at least `time_s` gets a new
/// bond, stress-free where it is, with strengths `strength_ratio` · (σ̄c, τ̄c). The contacts are
/// checked every `check_interval_s`.
struct BondHealing {
  double pressure_pa = 0;       // 0: no healing
  double time_s = 0;            // how long the stress must hold, s
  double strength_ratio = 1;    // healed strength / intact strength
  double check_interval_s = 0;  // between checks, s (> 0)
};

/// A pair pressed above the healing stress since `since_s` (not healed yet).
struct HealCandidate {
  std::int64_t id_i = 0, id_j = 0;
  double since_s = 0;
};

/// Which constraint gives a bonded step: the bond limit (Simulation::bond_time_step_limit_s).
struct BondStepLimit {
  double dt_s = 0;               // the largest step the bonds allow (infinite without bonds)
  double omega_bound_rad_s = 0;  // the bound on the fastest bonded frequency
  std::int64_t sphere_id = -1;   // id of a sphere on the bounding row (−1: no bonds)
  int bonds_of_body = 0;         // intact bonds of that sphere's body
};

/// Steps per shortest (bounded) bonded period that the bond limit keeps by default
/// (bonds.steps_per_period): ω_max Δt ≤ 2π/10 = 0.63, a margin of 3 on velocity Verlet's
/// stability limit ω Δt < 2 (dem/BONDS.md "Time step").
inline constexpr double kStepsPerBondPeriod = 10.0;

class Simulation {
 public:
  explicit Simulation(SimulationSettings settings);

  // ---- set-up
  int add_material(const Material& m);
  /// Interaction properties of a material pair (symmetric).
  void set_pair(int a, int b, const PairProperties& p);
  int add_clump_template(const ClumpTemplate& t);
  int add_sphere(const Vector3& x, double radius_m, int material,
                 const Vector3& v = Vector3::Zero(), const Vector3& omega = Vector3::Zero());
  /// A clump of template `t`, its COM at `x`, body → world rotation `q`. Returns the clump index.
  int add_clump(int t, const Vector3& x, const Eigen::Quaterniond& q, int material,
                const Vector3& v = Vector3::Zero(), const Vector3& omega = Vector3::Zero());
  int add_plane(const PlaneWall& w);
  int add_cylinder(const CylinderWall& w);
  int add_mesh(MeshWall w);
  void set_factory(const FactorySettings& f, std::uint64_t seed);
  /// Called after every step (output, time series, scenario logic).
  void add_hook(std::function<void(Simulation&)> hook) { hooks_.push_back(std::move(hook)); }

  // ---- parallel bonds (dem/BONDS.md)
  /// The bond material (one for all pairs). InputError on a stiffness or strength that is not
  /// positive, λ̄ not positive or ζ negative.
  void set_bond_parameters(const BondParameters& p);
  const BondParameters& bond_parameters() const { return bond_params_; }
  /// Bonds every pair of spheres (not two members of one clump) whose surface gap is at most
  /// max_gap_ratio · min(R_i, R_j) (bond_forms) in the current configuration, stress-free, unless
  /// the pair holds a bond already (intact or broken: a broken bond never re-forms). `accept`,
  /// when given, must also return true for the pair's slots. Returns the number of new bonds.
  /// Needs set_bond_parameters first.
  std::size_t form_bonds(double max_gap_ratio, const std::function<bool(int, int)>& accept = {});
  const std::vector<Bond>& bonds() const { return bonds_; }
  std::size_t intact_bonds() const;
  /// Intact bonds per sphere slot.
  std::vector<int> intact_bond_counts() const;
  /// Largest stress ratio max(σ_max/σ̄c, τ_max/τ̄c) of the intact bonds of each sphere slot (0:
  /// none).
  std::vector<double> bond_stress_ratios() const;
  /// Elastic energy stored in the intact bonds, J (bond_strain_energy_j summed).
  double bond_energy_j() const;
  /// The largest step the intact bonds allow: the fastest frequency of the bonded, linearised
  /// system is bounded by block Gershgorin row sums of M^-1/2 K M^-1/2 over every body (the
  /// stiffnesses of its bonds add, its neighbours may move in antiphase), and the step keeps
  /// `steps_per_period` steps per period of that frequency (dem/BONDS.md "Time step").
  BondStepLimit bond_time_step_limit_s(double steps_per_period = kStepsPerBondPeriod) const;
  /// An estimate of the largest eigenvalue ω² of the same linearised bonded system (M^-1/2 K
  /// M^-1/2), rad²/s², from `iterations` Lanczos steps: the largest Ritz value plus its residual
  /// bound (dem/BONDS.md "Time step"). 0 without intact bonds. With `damping`, the same for the
  /// bonds' dashpots (M^-1/2 C M^-1/2, 1/s: the largest damping rate 2 ζ ω of any motion).
  double bond_max_eigenvalue_estimate(int iterations = 60, bool damping = false) const;
  /// Healing under pressure (BondHealing); InputError on a negative stress or time, a ratio
  /// outside (0, 10] or a check interval that is not positive. Needs set_bond_parameters first.
  /// Set-up, as the bond parameters: a restart sets it again.
  void set_bond_healing(const BondHealing& h);
  const BondHealing& bond_healing() const { return heal_; }
  /// One healing check now (step() calls it every check interval when healing is on): pairs
  /// pressed above the stress are listed with the time they started, and those held for the
  /// healing time are bonded. Returns the number of bonds healed.
  std::size_t heal_bonds();
  const std::vector<HealCandidate>& heal_candidates() const { return heal_pending_; }
  /// Healing events since the bonds formed (a pair may heal more than once).
  std::int64_t bonds_healed() const { return heals_total_; }
  /// Change the step (the bond limit after bonds formed). InputError unless positive.
  void set_time_step(double dt_s);

  // ---- running
  void step();
  void run(std::int64_t steps);

  // ---- state
  double time_s() const { return time_s_; }
  std::int64_t step_count() const { return step_; }
  double time_step_s() const { return settings_.time_step_s; }
  const SimulationSettings& settings() const { return settings_; }
  const SphereArrays& spheres() const { return s_; }
  SphereArrays& spheres() { return s_; }
  const ClumpArrays& clumps() const { return c_; }
  const std::vector<PlaneWall>& planes() const { return planes_; }
  std::vector<PlaneWall>& planes() { return planes_; }
  const std::vector<CylinderWall>& cylinders() const { return cylinders_; }
  const std::vector<MeshWall>& meshes() const { return meshes_; }
  std::vector<MeshWall>& meshes() { return meshes_; }
  const NeighborList& neighbors() const { return list_; }
  const std::vector<Material>& materials() const { return materials_; }
  const PairConstants& pair(int a, int b) const { return pairs_[a * n_materials() + b]; }
  int n_materials() const { return static_cast<int>(materials_.size()); }
  const std::vector<ClumpTemplate>& templates() const { return templates_; }
  /// Bodies: free spheres plus clumps.
  std::size_t bodies() const;
  std::int64_t rebuilds() const { return rebuilds_; }
  SystemEnergy energy() const;
  /// Contacts per sphere (touching pairs and wall contacts) from the last step.
  std::vector<int> contact_counts() const;
  /// Mean contacts per sphere.
  double mean_contacts() const;
  /// The smallest sphere radius (for the Rayleigh step check), m.
  double min_radius_m() const;
  /// Bytes of engine state per sphere (arrays + neighbour list + wall history).
  double bytes_per_sphere() const;

  // ---- persistence
  /// Full dynamic state (spheres, clumps, neighbour list with contact history, wall history and
  /// accumulators, factory RNG): a restart continues bit for bit at the same thread count. The
  /// set-up (materials, walls, templates, settings) is rebuilt from the config by the caller.
  void save_checkpoint(const std::filesystem::path& path) const;
  void load_checkpoint(const std::filesystem::path& path);
  /// Free spheres and clumps as CSV: x,y,z,radius,clump (clump members share an id; -1 free).
  void write_bed_csv(const std::filesystem::path& path) const;

 private:
  void ensure_neighbors();
  void rebuild(bool resort);
  void compute_forces();
  /// Advance every intact bond over `dt` (0: the first force evaluation, loads only) into
  /// bond_load_, in parallel over bonds (each bond writes only its own entry).
  void update_bonds(double dt);
  /// Add the bond loads of the spheres [lo, hi) in bond order (deterministic for any threads).
  void add_bond_loads(int lo, int hi);
  /// Slots of the bonded spheres and the per-sphere bond index (after a re-sort, a new sphere).
  void ensure_bond_index();
  struct WallStep;  // per-step wall data (plane positions, mesh frames, per-thread reactions)
  /// Pair loop. `fused` (no clumps): each thread also applies walls, gravity, the second half
  /// kick and the guard check to its own sphere range, so a step has few synchronisation points.
  /// Returns true when the guard found a bad sphere (fused only).
  bool pair_forces(bool fused);
  void wall_forces();
  void wall_prepare(WallStep& w, int nthreads);
  void wall_range(WallStep& w, int lo, int hi, int thread);
  void wall_finish(WallStep& w);
  /// Keep near_walls_ current (WallStep::near): recomputed after a rebuild, a checkpoint load,
  /// or when a static plane or cylinder changed (compared with the geometry it was made for).
  /// Returns false when there is no valid reference (no list yet).
  bool update_near_walls();
  /// Fused first half for free spheres only: kick, drift and the displacement check in one
  /// pass. Returns true when the list must be rebuilt.
  bool first_half_fused();
  void first_half();
  /// The second half kick of every sphere and clump, with the guard's test of every sphere:
  /// true when one failed (guard() then names it).
  bool second_half();
  /// Build the clump → member index when spheres or clumps changed since the last build.
  void ensure_clump_index();
  /// f(c, first member, end of members) for every clump c, in parallel over clumps.
  template <class F>
  void for_each_clump(F&& f);
  void guard() const;
  void insert_from_factory();
  double neighbor_extra_m() const;
  void update_pair_range();

  SimulationSettings settings_;
  SphereArrays s_;
  ClumpArrays c_;
  std::vector<Material> materials_;
  std::vector<PairProperties> pair_props_;
  std::vector<PairConstants> pairs_;
  std::vector<ClumpTemplate> templates_;
  std::vector<ClumpMassProperties> template_props_;
  std::vector<PlaneWall> planes_;
  std::vector<CylinderWall> cylinders_;
  std::vector<MeshWall> meshes_;
  std::vector<std::function<void(Simulation&)>> hooks_;

  NeighborList list_;
  CellGrid grid_;
  std::vector<Vector3> x_ref_;  // positions at the last rebuild
  bool list_valid_ = false;
  std::int64_t last_sort_step_ = -1000000000;
  std::int64_t rebuilds_ = 0;
  double max_range_m_ = 0;       // largest sphere–sphere interaction range beyond touching
  double max_wall_range_m_ = 0;  // the same against walls (R* = R)
  double max_radius_m_ = 0;

  // Plane and cylinder contact history: one entry per touching (sphere, wall), sorted by sphere
  // slot, then by wall (planes 0..planes-1, then cylinders planes + c); a sphere touching no wall
  // holds nothing. Each thread writes the entries of its sphere range of the step into its own
  // buffer (wall_contacts_out_), concatenated in thread order after the step (wall_finish).
  // Meshes: a short list per sphere.
  struct WallContact {
    int sphere, wall;
    ContactHistory history;
  };
  std::vector<WallContact> wall_contacts_;
  std::vector<std::vector<WallContact>> wall_contacts_out_;
  /// The dense per-sphere, per-wall history of the checkpoint (dem/checkpoint.hpp; planes
  /// [i * planes + p], cylinders [i * cylinders + c]) from the entries, and back.
  std::vector<ContactHistory> dense_wall_history(bool cylinders) const;
  void set_wall_history(const std::vector<ContactHistory>& planes,
                        const std::vector<ContactHistory>& cylinders);
  struct MeshContact {
    int mesh, triangle;
    Vector3 point_ref;  // contact point in the mesh's reference frame (matches across triangles)
    ContactHistory history;
    // Last step's load for the serial accumulation pass.
    Vector3 force_on_sphere, point_world;
    double normal_force_n, sliding_speed_m_s;
  };
  std::vector<std::vector<MeshContact>> mesh_history_;
  // Per sphere slot: bit w set when static wall w (the planes, then the cylinders; bit 31 for
  // every wall from 31 on) lies within r + skin/2 + the wall range of its position at the last
  // rebuild (x_ref_). A sphere cannot touch a wall whose bit is clear before the next rebuild
  // (every sphere stays within skin/2 of x_ref_ until then), and wall_range skips that wall for
  // it. Valid for the static-wall geometry near_walls_key_ and until the next rebuild.
  std::vector<std::uint32_t> near_walls_;
  std::vector<double> near_walls_key_;
  bool near_valid_ = false;

  // Clump → member spheres (CSR, ascending slot), rebuilt after a re-sort or a new clump.
  std::vector<int> clump_member_start_, clump_members_;
  bool clump_index_valid_ = false;
  // Each member's lever from its clump's centre (q · body offset), per entry of clump_members_,
  // as first_half computed it; second_half uses it while the index is the one it was made for.
  std::vector<Vector3> member_arm_;
  bool member_arm_valid_ = false;
  // 3 / (I1 + I2 + I3) of every clump, the rolling laws' scalar 1/I of a member's body, made
  // once per force evaluation by compute_forces (pair and wall contacts read it; the fused
  // free-sphere step has no clumps).
  std::vector<double> clump_inv_inertia_;

  // Parallel bonds, sorted by (id_i, id_j); the slots and the per-slot index are derived.
  BondParameters bond_params_;
  bool bond_params_set_ = false;
  std::vector<Bond> bonds_;
  struct BondSlots {
    int i, j;
  };
  std::vector<BondSlots> bond_slots_;
  std::vector<int> bond_of_slot_start_,
      bond_of_slot_;  // CSR: entries 2·bond + (0: side i, 1: side j)
  struct BondLoadOut {
    Vector3 force_on_i, torque_on_i, torque_on_j;
  };
  std::vector<BondLoadOut> bond_load_;
  bool bond_index_valid_ = false;
  BondHealing heal_;
  std::vector<HealCandidate> heal_pending_;  // sorted by (id_i, id_j)
  std::int64_t heals_total_ = 0;
  double next_heal_check_s_ = 0;
  bool first_evaluation_ = false;  // the step-0 force evaluation (bonds do not advance)

  // Per-thread force buffers of the pair loop, reduced in a fixed order (deterministic).
  std::vector<std::vector<Vector3>> thread_f_, thread_t_;
  std::vector<PairBatch> pair_batches_;  // per thread: contacts in lanes (dem/pair_lanes.hpp)

  double time_s_ = 0;
  std::int64_t step_ = 0;

  bool has_factory_ = false;
  FactorySettings factory_;
  std::mt19937_64 rng_;
  std::int64_t inserted_ = 0;
};

/// The static soil bin of the drill and cone scenarios as analytic walls (as LIGGGHTS
/// `wall/gran zplane` + `zcylinder`): the floor plane z = 0 ("bin_floor", normal +z) and the
/// vertical cylinder of `radius_m` about the z axis for 0 ≤ z ≤ `height_m` ("bin_wall"), both of
/// `material`. Contacts with the floor and the wall are separate (a sphere in the corner touches
/// both, as on a triangulated bin's concave corner).
void add_cylinder_bin(Simulation& sim, double radius_m, double height_m, int material);

}  // namespace auger::dem
