#include "convert.hpp"

#include "problems/errors.hpp"

#include <exception>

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

py::dict columnsToDict(const std::vector<std::pair<std::string, std::vector<double>>>& columns) {
  py::dict d;
  for (const auto& [name, values] : columns) d[py::str(name)] = toArray(values);
  return d;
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

}  // namespace symdock::python
