#pragma once
// Shared pieces of the Python module: numpy arrays over C++ memory, and the parts each source binds.
#include <nanobind/nanobind.h>
#include <nanobind/ndarray.h>

#include <Eigen/Core>
#include <string>
#include <vector>

#include "flexlink/table.hpp"

namespace flexlink::python {

namespace nb = nanobind;
using Array1 = nb::ndarray<nb::numpy, const double, nb::ndim<1>>;
using Array2 = nb::ndarray<nb::numpy, const double, nb::ndim<2>>;

//! A read-only numpy view of `n` doubles at `data`, kept alive by `owner` (no copy).
inline Array1 view(const double* data, std::size_t n, nb::handle owner) { return Array1(data, {n}, owner); }
inline Array1 view(const std::vector<double>& v, nb::handle owner) { return view(v.data(), v.size(), owner); }
//! A read-only view of a column-major matrix (rows × cols, Fortran order), kept alive by `owner`.
inline Array2 view(const Eigen::MatrixXd& m, nb::handle owner) {
  return Array2(m.data(), {static_cast<std::size_t>(m.rows()), static_cast<std::size_t>(m.cols())}, owner,
                {1, static_cast<int64_t>(m.rows())});
}

//! A numpy array of n T that owns its memory (zeros); `data` is where C++ writes into it.
template <class T>
nb::object owned_array(std::size_t n, T*& data) {
  data = new T[n ? n : 1]();
  nb::capsule owner(data, [](void* p) noexcept { delete[] static_cast<T*>(p); });
  return nb::cast(nb::ndarray<nb::numpy, T, nb::ndim<1>>(data, {n}, owner));
}

//! A numpy array that owns a copy of `v`.
nb::object copy_array(const std::vector<double>& v);
//! A dict column name → numpy array (copies) of `table`.
nb::dict table_dict(const CsvTable& table);

void bind_simulation(nb::module_& m);  // scenarios, simulate, controllers written in Python
void bind_model(nb::module_& m);       // plants, modes, transfer functions, linearize, planners
void bind_diagnosis(nb::module_& m);   // recordings, diagnose, identify

}  // namespace flexlink::python
