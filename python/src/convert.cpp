#include "convert.hpp"

#include "problems/errors.hpp"

#include <chrono>
#include <cstdlib>
#include <exception>
#include <future>
#include <sstream>

namespace symdock::python {

py::object toPython(const nlohmann::ordered_json& j) {
  using V = nlohmann::ordered_json::value_t;
  switch (j.type()) {
    case V::null: return py::none();
    case V::boolean: return py::bool_(j.get<bool>());
    case V::number_integer: return py::int_(j.get<std::int64_t>());
    case V::number_unsigned: return py::int_(j.get<std::uint64_t>());
    case V::number_float: return py::float_(j.get<double>());
    case V::string: return py::str(j.get_ref<const std::string&>());
    case V::array: {
      py::list l;
      for (const auto& v : j) l.append(toPython(v));
      return l;
    }
    case V::object: {
      py::dict d;
      for (const auto& [k, v] : j.items()) d[py::str(k)] = toPython(v);
      return d;
    }
    case V::binary:
    case V::discarded: break;
  }
  throw InternalError("toPython: a JSON value of an unexpected type");
}

py::array_t<double> toArray(const std::vector<double>& values) {
  py::array_t<double> a(static_cast<py::ssize_t>(values.size()));
  std::copy(values.begin(), values.end(), a.mutable_data());
  return a;
}

py::array_t<double> pointsArray(const Points2& points) {
  const auto k = static_cast<py::ssize_t>(points.cols());
  py::array_t<double> a({k, py::ssize_t{2}});
  auto m = a.mutable_unchecked<2>();
  for (py::ssize_t i = 0; i < k; ++i) {
    m(i, 0) = points(0, i);
    m(i, 1) = points(1, i);
  }
  return a;
}

py::array_t<double> pointsArray(const std::vector<Vec2>& points) {
  const auto k = static_cast<py::ssize_t>(points.size());
  py::array_t<double> a({k, py::ssize_t{2}});
  auto m = a.mutable_unchecked<2>();
  for (py::ssize_t i = 0; i < k; ++i) {
    m(i, 0) = points[static_cast<std::size_t>(i)].x();
    m(i, 1) = points[static_cast<std::size_t>(i)].y();
  }
  return a;
}

py::array_t<double> rowsArray(const std::vector<VecX>& rows) {
  const auto k = static_cast<py::ssize_t>(rows.size());
  const py::ssize_t j = rows.empty() ? 0 : static_cast<py::ssize_t>(rows.front().size());
  py::array_t<double> a({k, j});
  auto m = a.mutable_unchecked<2>();
  for (py::ssize_t i = 0; i < k; ++i) {
    const VecX& r = rows[static_cast<std::size_t>(i)];
    if (r.size() != j) throw InternalError("rowsArray: rows of different sizes");
    for (py::ssize_t c = 0; c < j; ++c) m(i, c) = r(c);
  }
  return a;
}

py::object record(const char* name, const py::dict& columns, const py::dict& fields) {
  return py::module_::import("symdock").attr(name)(columns, **fields);
}

py::list exitCodeTable() {
  py::list l;
  for (const ExitCodeInfo& e : kExitCodes) {
    l.append(py::make_tuple(static_cast<int>(e.code), e.name, e.python_class, e.description));
  }
  return l;
}

py::dict columnsToDict(const std::vector<std::pair<std::string, std::vector<double>>>& columns) {
  py::dict d;
  for (const auto& [name, values] : columns) d[py::str(name)] = toArray(values);
  return d;
}

namespace {

std::vector<std::string> splitCells(const std::string& line) {
  std::vector<std::string> cells;
  std::stringstream ss(line);
  std::string c;
  while (std::getline(ss, c, ',')) cells.push_back(c);
  if (!line.empty() && line.back() == ',') cells.emplace_back();
  return cells;
}

bool parseNumber(const std::string& c, double& v) {
  if (c.empty()) {
    v = std::nan("");
    return true;
  }
  char* end = nullptr;
  v = std::strtod(c.c_str(), &end);
  return end == c.c_str() + c.size();
}

}  // namespace

py::dict csvColumns(const std::string& header, const std::vector<std::string>& rows) {
  std::vector<std::string> names = splitCells(header);
  for (std::string& n : names) n = n.substr(0, n.find(" ["));
  std::vector<std::vector<std::string>> cells;
  cells.reserve(rows.size());
  for (const std::string& r : rows) {
    cells.push_back(splitCells(r));
    if (cells.back().size() != names.size()) throw InternalError("csvColumns: a row has the wrong cell count");
  }
  py::dict d;
  for (std::size_t c = 0; c < names.size(); ++c) {
    std::vector<double> values(cells.size());
    bool numeric = true;
    for (std::size_t r = 0; r < cells.size() && numeric; ++r) numeric = parseNumber(cells[r][c], values[r]);
    if (numeric) {
      d[py::str(names[c])] = toArray(values);
    } else {
      py::list l;
      for (const auto& row : cells) l.append(py::str(row[c]));
      d[py::str(names[c])] = py::module_::import("numpy").attr("array")(l, "str");
    }
  }
  return d;
}

bool runInterruptible(const std::function<void()>& work, const std::function<void()>& stop,
                      const std::function<void()>& poll, std::chrono::milliseconds interval) {
  std::future<void> done = std::async(std::launch::async, work);
  bool interrupted = false;
  try {
    for (;;) {
      std::future_status st;
      {
        py::gil_scoped_release release;
        st = done.wait_for(interval);
      }
      if (poll) poll();
      if (st == std::future_status::ready) break;
      if (!interrupted && PyErr_CheckSignals() != 0) {
        PyErr_Clear();
        interrupted = true;
        stop();
      }
    }
  } catch (...) {
    // The poll raised: stop the work and wait for it before the exception leaves (it references
    // the caller's state).
    stop();
    {
      py::gil_scoped_release release;
      done.wait();
    }
    throw;
  }
  done.get();
  return interrupted;
}

void registerErrors() {
  py::register_exception_translator([](std::exception_ptr p) {
    try {
      if (p) std::rethrow_exception(p);
    } catch (const Error& e) {
      // symdock._error_class(code) is the symdock.Error subclass of that exit code (__init__.py).
      const int code = static_cast<int>(e.code());
      py::object cls = py::module_::import("symdock").attr("_error_class")(code);
      py::object exc = cls(py::str(e.what()), code);
      if (const auto* pe = dynamic_cast<const ProblemError*>(&e)) {
        exc.attr("file") = py::str(pe->file());
        exc.attr("field") = py::str(pe->field());
      }
      PyErr_SetObject(cls.ptr(), exc.ptr());
    }
  });
}

Dispersions dispersionsOf(const py::object& d) {
  if (d.is_none()) return {};
  if (py::isinstance<py::str>(d) || py::hasattr(d, "__fspath__")) {
    return loadDispersions(py::module_::import("os").attr("fspath")(d).cast<std::string>());
  }
  if (py::isinstance<py::dict>(d)) {
    // JSON is YAML: the dict goes through the dispersion file's parser and its checks.
    const std::string text = py::module_::import("json").attr("dumps")(d).cast<std::string>();
    return parseDispersions(text, "<dispersions>");
  }
  throw UsageError("dispersions: expected None, a file path or a dict");
}

}  // namespace symdock::python
