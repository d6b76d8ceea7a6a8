// The leg (and its ropes) as a MuJoCo plant: loads the MJCF of mjcf.hpp from
// memory (MuJoCo's virtual file system, no temp file), sets and reads the
// state, exposes MuJoCo's M(θ) (mj_fullM of qM), bias force C θ̇ + G
// (qfrc_bias), tendon lengths and Jacobians, and steps with rope tensions as
// actuator controls plus joint forces (qfrc_applied). Needs MuJoCo ≥ 2.2.
//
// Construction and loading may allocate and throw ConfigError (mj_loadXML is
// not thread-safe: MuJoCo keeps the last parsed XML in a global). Every other
// call is noexcept and allocation-free (MuJoCo works in its preallocated arena).
#pragma once

#include "rlc/cable/rope_geometry.hpp"
#include "rlc/cable/rope_kinematics.hpp"
#include "rlc/core/robot.hpp"
#include "rlc/core/validation.hpp"
#include "rlc/model/leg_model.hpp"
#include "rlc/model/leg_parameters.hpp"
#include "rlc/mujoco/mjcf.hpp"
#include "rlc/sim/leg_plant.hpp"

#include <mujoco/mujoco.h>
#include <Eigen/Core>

#include <array>
#include <cstdint>
#include <cstring>
#include <memory>
#include <optional>
#include <string>
#include <string_view>

namespace rlc {

struct MjModelDeleter {
  void operator()(mjModel* m) const noexcept { mj_deleteModel(m); }
};
struct MjDataDeleter {
  void operator()(mjData* d) const noexcept { mj_deleteData(d); }
};
using MjModelPtr = std::unique_ptr<mjModel, MjModelDeleter>;
using MjDataPtr = std::unique_ptr<mjData, MjDataDeleter>;

/// Compiles MJCF text with MuJoCo (through an in-memory VFS file). Throws
/// ConfigError carrying MuJoCo's message when parsing or compiling fails.
inline MjModelPtr load_mjcf_string(const std::string& xml) {
  static constexpr const char* kName = "rlc_model.xml";
  // mjVFS is ~2 MB: keep it off the stack.
  auto vfs = std::make_unique<mjVFS>();
  mj_defaultVFS(vfs.get());
  if (mj_makeEmptyFileVFS(vfs.get(), kName, static_cast<int>(xml.size())) != 0)
    detail::throw_config_error("mjcf", xml.size(), "could not create the MuJoCo VFS file");
  const int id = mj_findFileVFS(vfs.get(), kName);
  std::memcpy(vfs->filedata[id], xml.data(), xml.size());
  char error[1000] = "";
  mjModel* m = mj_loadXML(kName, vfs.get(), error, static_cast<int>(sizeof error));
  mj_deleteVFS(vfs.get());
  if (!m) detail::throw_config_error("mjcf", "<xml>", std::string("MuJoCo: ") + error);
  return MjModelPtr(m);
}

enum class MujocoStatus : std::uint8_t {
  kOk = 0,
  kInvalidInput,  ///< NaN/Inf in a state, tension or force: nothing changed
  kWarning,       ///< MuJoCo raised a warning (bad qacc, singular inertia...) during the call
};

[[nodiscard]] constexpr std::string_view to_string(MujocoStatus s) noexcept {
  switch (s) {
    case MujocoStatus::kOk:
      return "ok";
    case MujocoStatus::kInvalidInput:
      return "invalid_input";
    case MujocoStatus::kWarning:
      return "warning";
  }
  return "unknown";
}

/// rlc's leg, optionally with `Ropes` ropes, simulated by MuJoCo.
template <int Ropes = 6>
class MujocoLegPlant {
 public:
  using Vector2 = Eigen::Vector2d;
  using Matrix2 = Eigen::Matrix2d;
  using TensionVector = Eigen::Matrix<double, Ropes, 1>;
  using StructureMatrix = Eigen::Matrix<double, 2, Ropes>;
  using TendonJacobian = Eigen::Matrix<double, Ropes, 2>;

  /// Leg without ropes. Throws ConfigError (parameters, options, MuJoCo).
  explicit MujocoLegPlant(const LegParameters<double>& leg,
                          const LegMjcfOptions<Ropes>& options = {})
      : leg_(leg) {
    init(make_leg_mjcf<Ropes>(leg, nullptr, options), false);
  }

  /// Leg with ropes.
  MujocoLegPlant(const LegParameters<double>& leg, const RopeGeometry<double, Ropes>& ropes,
                 const LegMjcfOptions<Ropes>& options = {})
      : leg_(leg), ropes_(ropes) {
    init(make_leg_mjcf<Ropes>(leg, &ropes, options), true);
  }

  const mjModel* model() const noexcept { return model_.get(); }
  mjModel* model() noexcept { return model_.get(); }
  const mjData* data() const noexcept { return data_.get(); }
  mjData* data() noexcept { return data_.get(); }
  /// rlc's model of the same leg (E, V, and the reference dynamics).
  const LegModel<double>& leg() const noexcept { return leg_; }
  bool has_ropes() const noexcept { return ropes_.has_value(); }
  /// The rope geometry (has_ropes() must be true).
  const RopeGeometry<double, Ropes>& ropes() const noexcept { return *ropes_; }

  /// Sets θ, θ̇ (rad, rad/s), zero controls and applied forces, time kept, and
  /// runs mj_forward so that every query below refers to this state.
  [[nodiscard]] MujocoStatus set_state(const Vector2& q_rad, const Vector2& dq_rad_s) noexcept {
    if (!q_rad.allFinite() || !dq_rad_s.allFinite()) return MujocoStatus::kInvalidInput;
    mjData* d = data_.get();
    for (int j = 0; j < 2; ++j) {
      d->qpos[qpos_[j]] = q_rad[j];
      d->qvel[dof_[j]] = dq_rad_s[j];
    }
    mju_zero(d->qfrc_applied, model_->nv);
    if (model_->nu > 0) mju_zero(d->ctrl, model_->nu);
    return forward();
  }

  /// mj_forward at the current state, controls and applied forces.
  [[nodiscard]] MujocoStatus forward() noexcept {
    const int before = warnings();
    mj_forward(model_.get(), data_.get());
    return warnings() == before ? MujocoStatus::kOk : MujocoStatus::kWarning;
  }

  /// Current θ, θ̇ and MuJoCo's θ̈ (of the last forward pass).
  Vector2 position_rad() const noexcept { return gather(data_->qpos, qpos_); }
  Vector2 velocity_rad_s() const noexcept { return gather(data_->qvel, dof_); }
  Vector2 acceleration_rad_s2() const noexcept { return gather(data_->qacc, dof_); }
  double time_s() const noexcept { return data_->time; }

  /// M(θ) from MuJoCo's sparse qM (mj_fullM), kg·m².
  Matrix2 mass_matrix() const noexcept {
    mjtNum full[4];
    mj_fullM(model_.get(), full, data_->qM);
    Matrix2 m;
    for (int r = 0; r < 2; ++r)
      for (int c = 0; c < 2; ++c) m(r, c) = full[dof_[r] * 2 + dof_[c]];
    return m;
  }

  /// qfrc_bias = C(θ,θ̇)θ̇ + G(θ) (MuJoCo's RNE with θ̈ = 0), N·m.
  Vector2 bias_force_nm() const noexcept { return gather(data_->qfrc_bias, dof_); }
  /// qfrc_actuator: joint torque of the rope drives, N·m.
  Vector2 actuator_force_nm() const noexcept { return gather(data_->qfrc_actuator, dof_); }

  /// Rope lengths (ten_length), m. Zero without ropes.
  TensionVector rope_lengths_m() const noexcept {
    TensionVector l = TensionVector::Zero();
    if (has_ropes())
      for (int i = 0; i < Ropes; ++i) l[i] = data_->ten_length[tendon_[i]];
    return l;
  }

  /// ten_J = ∂l/∂θ (Ropes×2), m/rad; dense or sparse storage. Zero without ropes.
  TendonJacobian tendon_jacobian() const noexcept {
    TendonJacobian j = TendonJacobian::Zero();
    if (!has_ropes()) return j;
    const int nv = model_->nv;
    const bool sparse = mj_isSparse(model_.get());
    for (int i = 0; i < Ropes; ++i) {
      const int t = tendon_[i];
      for (int c = 0; c < 2; ++c) {
        if (!sparse) {
          j(i, c) = data_->ten_J[t * nv + dof_[c]];
        } else {
          const int adr = data_->ten_J_rowadr[t];
          for (int k = 0; k < data_->ten_J_rownnz[t]; ++k)
            if (data_->ten_J_colind[adr + k] == dof_[c]) j(i, c) = data_->ten_J[adr + k];
        }
      }
    }
    return j;
  }

  /// MuJoCo's structure matrix −ten_Jᵀ (2×Ropes): τ = (−ten_Jᵀ) T.
  StructureMatrix structure_matrix() const noexcept { return -tendon_jacobian().transpose(); }

  /// Sets the drives' controls (rope tensions, N; MuJoCo clamps them to
  /// [0, T_max]) and the applied joint force (N·m, e.g. −E − V − D), then
  /// mj_step (one timestep, the model's integrator, both held over the step).
  /// After a step the queries above refer to the state BEFORE the step until
  /// forward() is called; position/velocity are the new state.
  [[nodiscard]] MujocoStatus step(const TensionVector& tensions_n,
                                  const Vector2& joint_force_nm) noexcept {
    if (!tensions_n.allFinite() || !joint_force_nm.allFinite()) return MujocoStatus::kInvalidInput;
    mjData* d = data_.get();
    if (has_ropes())
      for (int i = 0; i < Ropes; ++i) d->ctrl[actuator_[i]] = tensions_n[i];
    for (int j = 0; j < 2; ++j) d->qfrc_applied[dof_[j]] = joint_force_nm[j];
    const int before = warnings();
    mj_step(model_.get(), d);
    return warnings() == before ? MujocoStatus::kOk : MujocoStatus::kWarning;
  }
  /// Step with joint forces only (no ropes or zero tensions).
  [[nodiscard]] MujocoStatus step(const Vector2& joint_force_nm) noexcept {
    return step(TensionVector::Zero(), joint_force_nm);
  }

  /// Model timestep (s); may be changed (> 0, finite).
  double timestep_s() const noexcept { return model_->opt.timestep; }
  [[nodiscard]] MujocoStatus set_timestep(double dt_s) noexcept {
    if (!(std::isfinite(dt_s) && dt_s > 0)) return MujocoStatus::kInvalidInput;
    model_->opt.timestep = dt_s;
    return MujocoStatus::kOk;
  }
  /// Sum of MuJoCo's warning counters since construction.
  int warnings() const noexcept {
    int n = 0;
    for (int i = 0; i < mjNWARNING; ++i) n += data_->warning[i].number;
    return n;
  }

 private:
  template <std::size_t N>
  static Vector2 gather(const mjtNum* v, const std::array<int, N>& idx) noexcept {
    return Vector2(v[idx[0]], v[idx[1]]);
  }

  int id(int type, const std::string& name) const {
    const int i = mj_name2id(model_.get(), type, name.c_str());
    if (i < 0) detail::throw_config_error("mjcf", name, "not found in the compiled MuJoCo model");
    return i;
  }

  void init(const std::string& xml, bool with_ropes) {
    model_ = load_mjcf_string(xml);
    data_ = MjDataPtr(mj_makeData(model_.get()));
    if (!data_) detail::throw_config_error("mjcf", "mjData", "mj_makeData failed");
    if (model_->nq != 2 || model_->nv != 2)
      detail::throw_config_error("mjcf.nv", model_->nv, "the leg model must have 2 DOF");
    const char* joints[2] = {"hip", "knee"};
    for (int j = 0; j < 2; ++j) {
      const int jid = id(mjOBJ_JOINT, joints[j]);
      qpos_[static_cast<std::size_t>(j)] = model_->jnt_qposadr[jid];
      dof_[static_cast<std::size_t>(j)] = model_->jnt_dofadr[jid];
    }
    if (with_ropes)
      for (int i = 0; i < Ropes; ++i) {
        const auto k = static_cast<std::size_t>(i);
        tendon_[k] = id(mjOBJ_TENDON, "rope_" + std::to_string(i));
        actuator_[k] = id(mjOBJ_ACTUATOR, "drive_" + std::to_string(i));
      }
    mj_forward(model_.get(), data_.get());
  }

  LegModel<double> leg_;
  std::optional<RopeGeometry<double, Ropes>> ropes_;
  MjModelPtr model_;
  MjDataPtr data_;
  std::array<int, 2> qpos_{}, dof_{};
  std::array<int, static_cast<std::size_t>(Ropes)> tendon_{}, actuator_{};
};

static_assert(LegPlant<MujocoLegPlant<kRopesPerLeg>>);

}  // namespace rlc
