#pragma once
/// \file identify.hpp
/// Identification without a physical model (issue #14 item 4, seed 002 sect. 5 steps 1-4): the frequency
/// responses from one input column to one or more output columns, estimated from the recording (Welch's H1
/// estimator, Hann segments with 50 % overlap, each segment detrended), and a truncated N-mode model fitted to
/// them — one denominator common to every output (the modes are the structure's, seed 002 step 4), N chosen by
/// the diagnosis' rule (an extra mode is kept when it lowers the held-out error by at least 20 % and ΔBIC < −10).
///
/// The fit is vector fitting (Gustavsen & Semlyen 1999) in the z plane: the poles are relocated by linear least
/// squares on σ(z) f(z) ≈ p(z), σ(z) = 1 + Σ c̃_k/(z − a_k), then the residues fitted with the poles fixed. Chosen over a
/// polynomial (Levy/Sanathanan-Koerner) fit of seed 002's (26) because its partial-fraction basis stays well
/// conditioned at 10+ poles, and over a subspace method because the seed's procedure is in the frequency
/// domain (the responses and coherences are what a user checks first). Seed 002's even-power form (26) is the
/// undamped limit; the fitted poles carry the damping the data show. The weights are the H1 estimate's inverse
/// standard deviation, √(2 n_d γ²/(1 − γ²)) / |Ĝ| (Bendat & Piersol), so the fit is relative and ignores bins
/// where the coherence γ² says the output is not caused by the input.
///
/// Held-out data: every third frequency bin is never fitted. Intervals: the model is refitted on the four time
/// quarters of the recording (started from the whole fit's poles); each mode's 95 % interval is the whole fit
/// ± t_{0.975,3} × (the quarters' standard deviation / 2).

#include <complex>
#include <string>
#include <vector>

namespace flexlink {

struct IdentifyOptions {
  int max_modes = 6;         //!< N is chosen among 1 … max_modes
  int real_poles = 2;        //!< real poles besides the modes (a hub's integrator, a motor's electrical/mechanical pole)
  bool direct_term = true;   //!< a feedthrough d per output (an accelerometer's response to torque has one)
  int segment = 0;           //!< Welch segment length in samples (0: the largest power of two ≤ samples/4)
  double f_min = 0.0;        //!< [Hz] band fitted (0: the second bin)
  double f_max = 0.0;        //!< [Hz] (0: 0.8 × Nyquist)
  int iterations = 12;       //!< pole relocations
};

//! A frequency response of each output to the input, on bins f_k = k / (segment Ts).
struct FrequencyResponse {
  std::vector<double> f;                                //!< [Hz]
  std::vector<std::vector<std::complex<double>>> G;     //!< per output, per bin
  std::vector<std::vector<double>> coherence;           //!< γ² per output, per bin
  int averages = 0;                                     //!< segments averaged
};

//! Welch's H1 = S_yu / S_uu with its coherence; NaN samples count as 0 (after the segment's mean).
FrequencyResponse frequency_response(const std::vector<double>& u, const std::vector<std::vector<double>>& y, double Ts,
                                     int segment);

//! A discrete-time rational model with common poles, f_j(z) = Σ_k r_jk/(z − a_k) + d_j (complex poles in conjugate
//! pairs): the sampled response of a zero-order-held input, so the continuous poles s_k = ln(a_k)/Ts are exact
//! (no half-sample delay or aliasing to absorb, which a continuous fit to sampled data needs extra poles for).
struct RationalModel {
  std::vector<std::complex<double>> poles;                  //!< a_k in the z plane
  std::vector<std::vector<std::complex<double>>> residues;  //!< per output, per pole
  std::vector<double> direct;                               //!< d_j
  double sample_period = 0.0;                               //!< Ts [s]
  std::complex<double> operator()(std::size_t output, double f_hz) const;  //!< f_j(e^{j 2π f Ts})
};

struct IdentifiedMode {
  double frequency = 0.0, damping = 0.0;                //!< [Hz], ζ
  double frequency_low = 0.0, frequency_high = 0.0;     //!< 95 % interval (NaN when the quarters did not all find it)
  double damping_low = 0.0, damping_high = 0.0;
  std::vector<double> gain;                             //!< per output: |residue| × 2 / ω, the mode's static gain
};

struct OrderCandidate {
  int modes = 0;  //!< N, the pole pairs the fit started from
  int pairs = 0;  //!< the oscillating pairs it ended with (a relocation can turn a pair into two real poles)
  double train = 0.0, heldout = 0.0;  //!< weighted RMS error of the fit (1 = the error of the estimate itself)
  double delta_bic = 0.0;             //!< against the chosen order below it
  bool kept = false;
};

struct Identification {
  std::vector<std::string> outputs;
  FrequencyResponse response;
  RationalModel model;
  std::vector<IdentifiedMode> modes;       //!< sorted by frequency
  std::vector<double> real_poles;          //!< [1/s] the continuous real poles ln|a|/Ts (≈ 0: an integrator)
  std::vector<OrderCandidate> orders;      //!< every N tried
  double residual_peak_hz = 0.0;           //!< where the fitted model leaves the largest weighted error
  double residual_peak_share = 0.0;        //!< that bin's share of the remaining weighted error energy
};

//! Identifies the modes from input `u` to outputs `y` sampled every `Ts` seconds. Throws InputError on too few
//! samples, a constant input, or a band without bins.
Identification identify(const std::vector<double>& u, const std::vector<std::vector<double>>& y,
                        const std::vector<std::string>& outputs, double Ts, const IdentifyOptions& options = {});

}  // namespace flexlink
