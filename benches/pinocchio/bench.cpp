// Pinocchio native and Pinocchio traced through CppADCodeGen, timed with the protocol of
// plantc's `cargo bench -p plantc-tests --bench dynamics`: 1024 seeded random states (every
// component uniform in +-2), rounds of whole passes lasting >= 2 ms, median of 11 rounds,
// ns per state. `--instructions NAME` runs one pass of one measurement only (for callgrind
// with --toggle-collect=*instruction_pass*). Built and run by `run.sh` (README.md).
#include <pinocchio/codegen/cppadcg-algo.hpp>
#include <pinocchio/parsers/urdf.hpp>
#include <pinocchio/algorithm/model.hpp>
#include <pinocchio/algorithm/frames.hpp>
#include <pinocchio/algorithm/jacobian.hpp>
#include <pinocchio/algorithm/rnea.hpp>
#include <pinocchio/algorithm/crba.hpp>

#include <algorithm>
#include <chrono>
#include <cstdio>
#include <cstring>
#include <functional>
#include <random>
#include <string>
#include <vector>

using namespace pinocchio;
typedef Eigen::VectorXd Vec;

// Gravity torque and tool Jacobian as CppADCodeGen functions, built the way Pinocchio's own
// CodeGenRNEA / CodeGenCRBA are.
struct CodeGenGravity : public CodeGenBase<double> {
  typedef CodeGenBase<double> Base;
  CodeGenGravity(const Model &model)
      : Base(model, model.nq, model.nv, "gravity", "cg_gravity_eval") {
    Base::build_jacobian = false;
  }
  void buildMap() override {
    CppAD::Independent(ad_X);
    ADConfigVectorType q = ad_X.segment(0, ad_model.nq);
    pinocchio::computeGeneralizedGravity(ad_model, ad_data, q);
    ad_Y = ad_data.g;
    ad_fun.Dependent(ad_X, ad_Y);
    ad_fun.optimize("no_compare_op");
  }
};

struct CodeGenJacobian : public CodeGenBase<double> {
  typedef CodeGenBase<double> Base;
  FrameIndex frame;
  CodeGenJacobian(const Model &model, FrameIndex frame)
      : Base(model, model.nq, 6 * model.nv, "jacobian", "cg_jacobian_eval"), frame(frame) {
    Base::build_jacobian = false;
  }
  void buildMap() override {
    CppAD::Independent(ad_X);
    ADConfigVectorType q = ad_X.segment(0, ad_model.nq);
    ADMatrixXs J = ADMatrixXs::Zero(6, ad_model.nv);
    pinocchio::computeFrameJacobian(ad_model, ad_data, q, frame, LOCAL_WORLD_ALIGNED, J);
    for (Eigen::Index c = 0; c < ad_model.nv; ++c)
      for (Eigen::Index r = 0; r < 6; ++r) ad_Y[c * 6 + r] = J(r, c);
    ad_fun.Dependent(ad_X, ad_Y);
    ad_fun.optimize("no_compare_op");
  }
};

// A generator whose last output can be read.
template <class G> struct Open : G {
  using G::G;
  const Eigen::VectorXd &out() const { return this->y; }
};

static volatile double sink;
static void consume(const double *values, size_t n) {
  double s = 0;
  for (size_t i = 0; i < n; ++i) s += values[i];
  sink = s;
}

struct Case {
  std::string name;
  std::function<void(size_t)> one;  // evaluates state i
};

__attribute__((noinline)) void instruction_pass(const Case &c, size_t states) {
  for (size_t i = 0; i < states; ++i) c.one(i);
}

static double ns_per_state(const Case &c, size_t states) {
  std::vector<double> rounds;
  for (int r = 0; r < 11; ++r) {
    size_t passes = 0;
    auto start = std::chrono::steady_clock::now();
    double elapsed = 0;
    do {
      instruction_pass(c, states);
      ++passes;
      elapsed = std::chrono::duration<double, std::nano>(std::chrono::steady_clock::now() - start)
                    .count();
    } while (elapsed < 2e6);
    rounds.push_back(elapsed / (passes * states));
  }
  std::sort(rounds.begin(), rounds.end());
  return rounds[5];
}

int main(int argc, char **argv) {
  if (argc < 4) {
    std::fprintf(stderr, "usage: bench ROBOT URDF TIP_FRAME [LOCKED_JOINT...] [--instructions NAME]\n");
    return 2;
  }
  std::string robot = argv[1];
  Model full;
  pinocchio::urdf::buildModel(argv[2], full);
  std::string tip = argv[3];
  std::string only;
  std::vector<JointIndex> locked;
  for (int a = 4; a < argc; ++a) {
    if (std::strcmp(argv[a], "--instructions") == 0 && a + 1 < argc) {
      only = argv[++a];
    } else {
      locked.push_back(full.getJointId(argv[a]));
    }
  }
  Model model = locked.empty() ? full : buildReducedModel(full, locked, neutral(full));
  Data data(model);
  const int n = model.nv;
  FrameIndex frame = model.getFrameId(tip);
  const size_t STATES = 1024;
  std::mt19937_64 rng(5);
  std::uniform_real_distribution<double> u(-2.0, 2.0);
  std::vector<Vec> q(STATES, Vec(n)), v(STATES, Vec(n)), a(STATES, Vec(n)), x3(STATES, Vec(3 * n));
  for (size_t i = 0; i < STATES; ++i) {
    for (int j = 0; j < n; ++j) { q[i][j] = u(rng); v[i][j] = u(rng); a[i][j] = u(rng); }
    x3[i] << q[i], v[i], a[i];
  }
  model.name = robot;
  Open<CodeGenRNEA<double>> cg_rnea(model);
  Open<CodeGenCRBA<double>> cg_crba(model);
  Open<CodeGenGravity> cg_gravity(model);
  Open<CodeGenJacobian> cg_jacobian(model, frame);
  for (CodeGenBase<double> *g : std::initializer_list<CodeGenBase<double> *>{
           &cg_rnea, &cg_crba, &cg_gravity, &cg_jacobian}) {
    g->initLib();
    g->loadLib(true, "/usr/bin/gcc", "-O3");
  }
  // The generated functions through CodeGenBase::evalFunction (GenericModel::ForwardZero on
  // the packed input), without the copies of the per-argument overloads.
  auto forward = [&](CodeGenBase<double> &g, const Vec &x) { g.evalFunction(x); };
  Data::MatrixXs J = Data::MatrixXs::Zero(6, n);
  std::vector<Case> cases = {
      {"inverse_dynamics native", [&](size_t i) { rnea(model, data, q[i], v[i], a[i]); consume(data.tau.data(), n); }},
      {"inverse_dynamics cppadcg", [&](size_t i) { cg_rnea.evalFunction(x3[i]); }},
      {"mass_matrix native", [&](size_t i) { crba(model, data, q[i], Convention::WORLD); consume(data.M.data(), n * n); }},
      {"mass_matrix cppadcg", [&](size_t i) { forward(cg_crba, q[i]); }},
      {"gravity_torque native", [&](size_t i) { computeGeneralizedGravity(model, data, q[i]); consume(data.g.data(), n); }},
      {"gravity_torque cppadcg", [&](size_t i) { forward(cg_gravity, q[i]); }},
      {"tool_jacobian native", [&](size_t i) { computeFrameJacobian(model, data, q[i], frame, LOCAL_WORLD_ALIGNED, J); consume(J.data(), 6 * n); }},
      {"tool_jacobian cppadcg", [&](size_t i) { forward(cg_jacobian, q[i]); }},
      {"coriolis_matrix native", [&](size_t i) { computeCoriolisMatrix(model, data, q[i], v[i]); consume(data.C.data(), n * n); }},
  };
  // Agreement of the two routes at one state (the generated libraries are the traced model).
  rnea(model, data, q[3], v[3], a[3]);
  cg_rnea.evalFunction(x3[3]);
  double diff = (data.tau - cg_rnea.out()).cwiseAbs().maxCoeff();
  computeGeneralizedGravity(model, data, q[3]);
  cg_gravity.evalFunction(q[3]);
  diff = std::max(diff, (data.g - cg_gravity.out()).cwiseAbs().maxCoeff());
  computeFrameJacobian(model, data, q[3], frame, LOCAL_WORLD_ALIGNED, J);
  cg_jacobian.evalFunction(q[3]);
  for (int c = 0; c < n; ++c)
    for (int r = 0; r < 6; ++r) diff = std::max(diff, std::abs(J(r, c) - cg_jacobian.out()[c * 6 + r]));
  std::fprintf(stderr, "%s: nv = %d, native vs cppadcg (tau, g, J) max |diff| = %.3e\n", robot.c_str(), n, diff);
  for (const Case &c : cases) {
    if (!only.empty()) {
      if (c.name == only) instruction_pass(c, STATES);
      continue;
    }
    std::printf("%s %-26s %8.1f ns\n", robot.c_str(), c.name.c_str(), ns_per_state(c, STATES));
  }
  return 0;
}
