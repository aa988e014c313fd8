// Block types that exist only in the co-simulation tests: a discrete block with declared
// state, one with internal (committed) state like the CFD block, a moded block, and fault
// injectors (a block that stalls, one that throws) plus one that must be refused remotely.
#include <chrono>
#include <thread>

#include "runtime/core/errors.h"
#include "runtime/core/registry.h"

namespace aeroblocks::cosimtest {

// z_{k+1} = z_k + u_k; outputs "z" = z_k (no feedthrough) and "zu" = z_k + u_k (feedthrough).
class Accumulator final : public Block {
 public:
  static BlockSchema schema() {
    BlockSchema s;
    s.type = "cosimtest.accumulator";
    s.summary = "test: discrete running sum";
    s.params = {vector_param("z0", "initial sum") | with_default(json_zero())};
    s.sample_time = "discrete: needs sample_time";
    return s;
  }
  explicit Accumulator(const BlockConfig& config) : Block("cosimtest.accumulator") {
    if (!config.sample_time || config.sample_time->kind != SampleKind::kDiscrete) {
      config.params.fail("sample_time", "a discrete sample time is required");
    }
    const Eigen::VectorXd z0 = config.params.vector("z0");
    declare_input("u", static_cast<int>(z0.size()));
    declare_output("z", static_cast<int>(z0.size()), Feedthrough::kNone);
    declare_output("zu", static_cast<int>(z0.size()), Feedthrough::kAll);
    declare_discrete_state(std::vector<double>(z0.data(), z0.data() + z0.size()));
    declare_sample_time(*config.sample_time);
  }
  void outputs(const BlockContext& ctx, const BlockOutputs& y) const override {
    const auto u = ctx.input(0);
    for (int i = 0; i < ctx.nxd; ++i) {
      y[0][i] = ctx.xd[i];
      y[1][i] = ctx.xd[i] + u[i];
    }
  }
  void discrete_update(const BlockContext& ctx, std::span<double> next) override {
    const auto u = ctx.input(0);
    for (int i = 0; i < ctx.nxd; ++i) next[i] = ctx.xd[i] + u[i];
  }

 private:
  static nlohmann::json json_zero() { return nlohmann::json::array({0.0}); }
};
AEROBLOCKS_REGISTER_BLOCK(Accumulator);

// Internal state swapped in by commit_discrete_update (no declared state vector), with the
// time of the last update mixed in so that a wrong update time shows: s += u * (1 + t).
class InternalSum final : public Block {
 public:
  static BlockSchema schema() {
    BlockSchema s;
    s.type = "cosimtest.internal_sum";
    s.summary = "test: discrete sum held outside the state vector";
    s.sample_time = "discrete: needs sample_time";
    return s;
  }
  explicit InternalSum(const BlockConfig& config) : Block("cosimtest.internal_sum") {
    if (!config.sample_time) config.params.fail("sample_time", "a sample time is required");
    declare_input("u", 1);
    declare_output("s", 1, Feedthrough::kNone);
    declare_sample_time(*config.sample_time);
  }
  void outputs(const BlockContext&, const BlockOutputs& y) const override { y[0][0] = sum_; }
  void discrete_update(const BlockContext& ctx, std::span<double>) override {
    next_ = sum_ + ctx.input_scalar(0) * (1.0 + ctx.t);
  }
  void commit_discrete_update() override { sum_ = next_; }

 private:
  double sum_ = 0.0, next_ = 0.0;
};
AEROBLOCKS_REGISTER_BLOCK(InternalSum);

// y = mode * u, with mode = sign(u) (+1 for u >= 0) chosen only when not integrating.
class SignHold final : public Block {
 public:
  static BlockSchema schema() {
    BlockSchema s;
    s.type = "cosimtest.sign_hold";
    s.summary = "test: mode set from the input outside integration";
    s.sample_time = "continuous";
    return s;
  }
  explicit SignHold(const BlockConfig&) : Block("cosimtest.sign_hold") {
    declare_input("u", 1);
    declare_output("y", 1, Feedthrough::kAll);
    declare_modes({1});
    declare_sample_time(SampleTime::continuous());
  }
  void outputs(const BlockContext& ctx, const BlockOutputs& y) const override {
    const double u = ctx.input_scalar(0);
    if (!ctx.integrating) ctx.mode[0] = u >= 0 ? 1 : -1;
    y[0][0] = ctx.mode[0] * u;
  }
};
AEROBLOCKS_REGISTER_BLOCK(SignHold);

// y = u, but outputs() sleeps delay_s once t >= after_t (a stalled peer).
class Sleeper final : public Block {
 public:
  static BlockSchema schema() {
    BlockSchema s;
    s.type = "cosimtest.sleeper";
    s.summary = "test: stalls";
    s.params = {number_param("delay_s", "stall") | with_default(1.0), number_param("after_t", "from") | with_default(0.0)};
    s.sample_time = "inherited";
    return s;
  }
  explicit Sleeper(const BlockConfig& c)
      : Block("cosimtest.sleeper"), delay_(c.params.number("delay_s")), after_(c.params.number("after_t")) {
    declare_input("u", 1);
    declare_output("y", 1, Feedthrough::kAll);
  }
  void outputs(const BlockContext& ctx, const BlockOutputs& y) const override {
    if (ctx.t >= after_) std::this_thread::sleep_for(std::chrono::duration<double>(delay_));
    y[0][0] = ctx.input_scalar(0);
  }

 private:
  double delay_, after_;
};
AEROBLOCKS_REGISTER_BLOCK(Sleeper);

// y = u, but outputs() throws a RunError once t >= at_t (a block failing in the server).
class Thrower final : public Block {
 public:
  static BlockSchema schema() {
    BlockSchema s;
    s.type = "cosimtest.thrower";
    s.summary = "test: fails";
    s.params = {number_param("at_t", "from") | with_default(0.0)};
    s.sample_time = "inherited";
    return s;
  }
  explicit Thrower(const BlockConfig& c) : Block("cosimtest.thrower"), at_(c.params.number("at_t")) {
    declare_input("u", 1);
    declare_output("y", 1, Feedthrough::kAll);
  }
  void outputs(const BlockContext& ctx, const BlockOutputs& y) const override {
    if (ctx.t >= at_) throw RunError("the flow solver diverged (test)");
    y[0][0] = ctx.input_scalar(0);
  }

 private:
  double at_;
};
AEROBLOCKS_REGISTER_BLOCK(Thrower);

// xdot = u: continuous state, which must stay with the diagram's solver.
class Integrator final : public Block {
 public:
  static BlockSchema schema() {
    BlockSchema s;
    s.type = "cosimtest.integrator";
    s.summary = "test: continuous state";
    s.sample_time = "continuous";
    return s;
  }
  explicit Integrator(const BlockConfig&) : Block("cosimtest.integrator") {
    declare_input("u", 1);
    declare_output("x", 1, Feedthrough::kNone);
    declare_continuous_state({0.0});
    declare_sample_time(SampleTime::continuous());
  }
  void outputs(const BlockContext& ctx, const BlockOutputs& y) const override { y[0][0] = ctx.x[0]; }
  void derivatives(const BlockContext& ctx, std::span<double> xdot) const override { xdot[0] = ctx.input_scalar(0); }
};
AEROBLOCKS_REGISTER_BLOCK(Integrator);

}  // namespace aeroblocks::cosimtest
