#pragma once
// Internal (truth plants): Gauss-Legendre points and weights on [-1, 1] — 6 points (exact to degree 11 on an
// element: the mass integrals with foreshortening), 5 points (the exact curvature's U_4, degree 6) and 3 points (the partial integrals ∫N'N'ᵀ, degree 4).

namespace flexlink::detail {

inline constexpr double kG6x[6] = {-0.9324695142031521, -0.6612093864662645, -0.2386191860831969,
                                   0.2386191860831969,  0.6612093864662645,  0.9324695142031521};
inline constexpr double kG6w[6] = {0.1713244923791704, 0.3607615730481386, 0.4679139345726910,
                                   0.4679139345726910, 0.3607615730481386, 0.1713244923791704};
inline constexpr double kG5x[5] = {-0.9061798459386640, -0.5384693101056831, 0.0, 0.5384693101056831, 0.9061798459386640};
inline constexpr double kG5w[5] = {0.2369268850561891, 0.4786286704993665, 0.5688888888888889, 0.4786286704993665,
                                   0.2369268850561891};
inline constexpr double kG3x[3] = {-0.7745966692414834, 0.0, 0.7745966692414834};
inline constexpr double kG3w[3] = {5.0 / 9.0, 8.0 / 9.0, 5.0 / 9.0};

}  // namespace flexlink::detail
