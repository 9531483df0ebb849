#pragma once
/// \file recording.hpp
/// A recording of a real (or truth-plant) arm: a CSV with a header, `t` strictly increasing (uniform or
/// not), the applied input column(s) named by the scenario's `input.column`, and one column per sensor
/// (NAME_x, NAME_y for tip_position). Empty or NaN sensor cells are missing samples: kept as NaN, counted,
/// and left out of every fit; so are cells no model can match (infinite, or beyond ±1e150) and the samples of
/// a channel stuck at its rail (saturated), each with a note. Refused with an InputError naming the row and
/// column: everything else that is wrong, a channel with no spread (constant), and a sampling too coarse for
/// the scenario's modes (a mode above the Nyquist frequency).

#include <string>
#include <vector>

#include "flexlink/io/scenario.hpp"

namespace flexlink {

struct Recording {
  std::string path;
  std::vector<double> t;                        //!< sample times [s], strictly increasing
  std::vector<std::string> input_names;         //!< one per joint
  std::vector<std::vector<double>> inputs;      //!< applied joint torques, complete (no missing cells)
  std::vector<std::string> channel_names;       //!< sensor columns, in the scenario's order
  std::vector<std::vector<double>> channels;    //!< measured values, NaN where missing
  std::vector<std::size_t> missing;             //!< missing samples per channel
  double sample_period = 0.0;                   //!< median spacing of t [s]
  bool uniform = false;                         //!< spacing within 1e-6 relative of the median everywhere
  //! What the loader set aside, one line each (cells beyond any model, a channel at its rail, a command over
  //! the drive's limit); flexdiag prints them and report.json lists them as "notes".
  std::vector<std::string> notes;

  std::size_t samples() const { return t.size(); }
  //! Index of a channel by name, or -1.
  int channel(const std::string& name) const;
};

//! Minimum number of samples a recording must have to be diagnosed.
constexpr std::size_t kMinimumRecordingSamples = 100;

//! Reads and checks a recording for `scenario` (its input.columns and sensors). `input_columns` overrides
//! the scenario's input columns when not empty.
Recording load_recording(const std::string& path, const Scenario& scenario,
                         const std::vector<std::string>& input_columns = {});

}  // namespace flexlink
