// Pinocchio's ABA on a planar chain of N revolute joints (each a 0.3 m, 0.45 kg link with its centre of mass
// halfway), timed like flexlink_bench's ForwardDynamics: random q, v, τ fixed, the median of 5 runs of
// 200 000 / N calls. Built by scripts/bench_peers.sh against the pip-installed Pinocchio (the `pin` wheel);
// not part of flexlink. Prints "pinocchio_aba N ns".
#include <algorithm>
#include <chrono>
#include <cstdio>
#include <cstdlib>
#include <vector>

#include <pinocchio/algorithm/aba.hpp>
#include <pinocchio/multibody.hpp>

int main(int argc, char** argv) {
  for (int a = 1; a < argc; ++a) {
    const int n = std::atoi(argv[a]);
    pinocchio::Model model;
    pinocchio::JointIndex parent = 0;
    for (int i = 0; i < n; ++i) {
      const pinocchio::SE3 placement(Eigen::Matrix3d::Identity(), Eigen::Vector3d(i == 0 ? 0.0 : 0.3, 0.0, 0.0));
      parent = model.addJoint(parent, pinocchio::JointModelRZ(), placement, "j" + std::to_string(i));
      model.appendBodyToJoint(parent, pinocchio::Inertia(0.45, Eigen::Vector3d(0.15, 0.0, 0.0),
                                                         Eigen::Vector3d(1e-4, 3.4e-3, 3.4e-3).asDiagonal().toDenseMatrix()));
    }
    model.gravity.linear(Eigen::Vector3d(0.0, -9.81, 0.0));
    pinocchio::Data data(model);
    std::srand(7);
    const Eigen::VectorXd q = Eigen::VectorXd::Random(model.nq), v = Eigen::VectorXd::Random(model.nv),
                          tau = Eigen::VectorXd::Random(model.nv);
    const int calls = std::max(2000, 200000 / n);
    std::vector<double> runs;
    double sink = 0.0;
    for (int r = 0; r < 5; ++r) {
      const auto t0 = std::chrono::steady_clock::now();
      for (int k = 0; k < calls; ++k) sink += pinocchio::aba(model, data, q, v, tau)(0);
      const auto t1 = std::chrono::steady_clock::now();
      runs.push_back(std::chrono::duration<double, std::nano>(t1 - t0).count() / calls);
    }
    std::sort(runs.begin(), runs.end());
    std::printf("pinocchio_aba %d %.1f\n", n, runs[2]);
    if (sink == 0.123456) std::printf("\n");
  }
}
