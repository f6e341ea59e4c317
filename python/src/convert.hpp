// Conversions between the libraries' types and Python objects: JSON reports as dicts, columns as
// numpy arrays, symdock::Error as the symdock.Error subclass of its exit code.
#pragma once

#include "campaign/dispersions.hpp"
#include "kinematics/types.hpp"

#include <nlohmann/json.hpp>
#include <pybind11/numpy.h>
#include <pybind11/pybind11.h>

#include <chrono>
#include <functional>
#include <string>
#include <utility>
#include <vector>

namespace symdock::python {

namespace py = pybind11;

/// A JSON value as the Python object json.loads would give (dicts keep the key order).
py::object toPython(const nlohmann::ordered_json& j);

/// A copy of `values` as a 1-D float64 array.
py::array_t<double> toArray(const std::vector<double>& values);

/// Points (one per column, 2 x K) as a (K, 2) float64 array.
py::array_t<double> pointsArray(const Points2& points);
/// Points as a (K, 2) float64 array.
py::array_t<double> pointsArray(const std::vector<Vec2>& points);
/// Vectors of equal size J as a (K, J) float64 array (K = 0: shape (0, 0)).
py::array_t<double> rowsArray(const std::vector<VecX>& rows);

/// Named columns of equal length as a dict of 1-D float64 arrays, in the given order.
py::dict columnsToDict(const std::vector<std::pair<std::string, std::vector<double>>>& columns);

/// A CSV text's columns (header row first, "name [unit]" keyed by name) as numpy arrays: float64
/// (NaN for an empty cell) where every cell is a number, else an array of str.
py::dict csvColumns(const std::string& header, const std::vector<std::string>& rows);

/// Runs `work` on another thread with the GIL released; while it runs, the calling thread checks
/// for Python signals (Ctrl-C) every `interval` and calls `stop` on the first, and calls `poll` (when
/// given) with the GIL held after every wait and once more at the end. Rethrows work's exception;
/// when `poll` throws, calls `stop`, waits for `work` and rethrows poll's. Returns true when a
/// signal arrived (its Python exception is then cleared).
bool runInterruptible(const std::function<void()>& work, const std::function<void()>& stop,
                      const std::function<void()>& poll = {},
                      std::chrono::milliseconds interval = std::chrono::milliseconds(100));

/// An instance of the pure-Python class symdock.<name> (symdock/_records.py: a dict of numpy
/// columns with its arrays as attributes), made from `columns` and the keyword arguments `fields`.
py::object record(const char* name, const py::dict& columns, const py::dict& fields);

/// SYMDOCK_EXIT_CODES (problems/errors.hpp) as a list of (code, name, Python class, description).
py::list exitCodeTable();

/// Installs the translator that raises symdock.Error subclasses for symdock::Error (by exit code).
void registerErrors();

/// The dispersions of a Python argument: None (the defaults), a dispersion file's path (str or
/// os.PathLike) or a dict of its fields (the file's parser and checks). UsageError otherwise.
Dispersions dispersionsOf(const py::object& d);

}  // namespace symdock::python
