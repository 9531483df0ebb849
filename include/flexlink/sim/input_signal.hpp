#pragma once
/// \file input_signal.hpp
/// Open-loop joint torques: step, pulse, or a replayed CSV column (zero-order hold or linear).

#include <Eigen/Core>
#include <vector>

#include "flexlink/sim/setup.hpp"

namespace flexlink {

class InputSignal {
 public:
  InputSignal() = default;
  //! Builds the signal for `joints` joints from its samples (a file input's are read by io/run.hpp's
  //! read_input_file()); InputError on bad samples.
  InputSignal(const InputSpec& spec, int joints);

  //! u(t), right-continuous: the value applied from t on. Zero before a file's first sample; a file's
  //! last value is held after its end.
  void evaluate(double t, Eigen::Ref<Eigen::VectorXd> u) const;
  //! True when the signal is constant between breakpoints (step, pulse, zoh file).
  bool piecewise_constant() const {
    if (spec_.kind == InputKind::Function) return spec_.function_piecewise_constant;
    return spec_.kind != InputKind::File || spec_.interpolation == Interpolation::Zoh;
  }
  //! Times in (0, t_end) where u or its slope jumps; the integrator restarts there.
  std::vector<double> breakpoints(double t_end) const;
  const InputSpec& spec() const { return spec_; }

 private:
  InputSpec spec_;
  int joints_ = 0;
  std::vector<double> t_;                 // file sample times
  std::vector<std::vector<double>> u_;    // file samples, one vector per joint
};

}  // namespace flexlink
