// pybind11 shell of the compiled bag reader (bag/column_reader.h): tactile_grasp_controller.
// _bag_columns.Reader yields a ROS 1 bag's columnar topics as batches of numpy arrays and its
// other wanted topics as bytes. The GIL is released while the bag is read and decoded. The
// arrays are made by numpy.empty and filled through the buffer protocol, so the module does not
// depend on numpy's C API (nor on the numpy version it was built against).
#include <pybind11/pybind11.h>
#include <pybind11/stl.h>

#include <cstring>
#include <limits>
#include <memory>
#include <mutex>

#include "tactile_grasp_controller/bag/column_reader.h"

namespace py = pybind11;
using namespace tactile_grasp_controller::bag;

namespace {

py::str text(const std::string& value) {
  PyObject* decoded =
      PyUnicode_DecodeUTF8(value.data(), static_cast<Py_ssize_t>(value.size()), "replace");
  if (decoded == nullptr) throw py::error_already_set();
  return py::reinterpret_steal<py::str>(decoded);
}

Kind kindArgument(const std::string& name, const char* argument) {
  const auto kind = kindNamed(name);
  if (!kind) {
    throw py::value_error(std::string(argument) + ": unknown kind '" + name +
                          "' (joint_states, controller_state, tactile, grasp_state)");
  }
  return *kind;
}

class PyReader {
 public:
  PyReader(const py::object& path, const std::map<std::string, std::string>& columns,
           const std::vector<std::string>& raw,
           const std::map<std::string, std::vector<std::string>>& digests,
           std::optional<int64_t> start, std::optional<int64_t> stop, int64_t batch_messages) {
    if (batch_messages < 1) throw py::value_error("batch_messages must be at least 1");
    ReaderOptions options;
    for (const auto& [kind, topic] : columns) {
      options.columns[kindArgument(kind, "columns")] = topic;
    }
    options.raw = raw;
    for (const auto& [kind, md5sums] : digests) {
      options.digests[kindArgument(kind, "digests")] = md5sums;
    }
    options.start = start;
    options.stop = stop;
    options.batch_messages = static_cast<std::size_t>(batch_messages);
    const auto file = py::module_::import("os").attr("fsdecode")(path).cast<std::string>();
    empty_ = py::module_::import("numpy").attr("empty");
    {
      py::gil_scoped_release release;
      reader_ = std::make_unique<ColumnReader>(file, options);
    }
  }

  py::list connections() const {
    py::list out;
    for (const Connection& c : reader_->connections()) {
      py::dict entry;
      entry["id"] = c.id;
      entry["topic"] = text(c.topic);
      entry["type"] = text(c.type);
      entry["md5sum"] = text(c.md5sum);
      entry["message_definition"] = text(c.message_definition);
      out.append(entry);
    }
    return out;
  }

  std::optional<std::pair<int64_t, int64_t>> timeRange() const { return reader_->timeRange(); }

  py::list nameSets() {
    std::lock_guard<std::mutex> lock(mutex_);
    const auto& lists = reader_->nameSets().lists();
    for (std::size_t i = py::len(name_sets_); i < lists.size(); ++i) {
      py::tuple names(lists[i].size());
      for (std::size_t j = 0; j < lists[i].size(); ++j) names[j] = text(lists[i][j]);
      name_sets_.append(names);
    }
    py::list copy;  // the caller's to change
    for (const auto& names : name_sets_) copy.append(names);
    return copy;
  }

  py::object nextBatch() {
    ColumnBatch batch;
    bool more;
    {
      py::gil_scoped_release release;
      std::lock_guard<std::mutex> lock(mutex_);
      more = reader_->next(batch);
    }
    if (!more) return py::none();
    py::dict out;
    out["end"] = batch.end;
    const auto& js = batch.joint_states;
    out["joint_states"] =
        py::dict(py::arg("t") = vector(js.t, "int64"), py::arg("names") = vector(js.names, "int32"),
                 py::arg("position") = matrix(js.position, js.t.size(), js.width, "float64", kNaN));
    const auto& cs = batch.controller_state;
    const std::size_t n_cs = cs.t.size();
    out["controller_state"] =
        py::dict(py::arg("t") = vector(cs.t, "int64"), py::arg("names") = vector(cs.names, "int32"),
                 py::arg("desired") = matrix(cs.desired, n_cs, cs.width, "float64", kNaN),
                 py::arg("actual") = matrix(cs.actual, n_cs, cs.width, "float64", kNaN));
    const auto& ta = batch.tactile;
    out["tactile"] =
        py::dict(py::arg("t") = vector(ta.t, "int64"), py::arg("stamp") = vector(ta.stamp, "int64"),
                 py::arg("names") = vector(ta.names, "int32"),
                 py::arg("force") = matrix(ta.force, ta.t.size(), ta.width, "float64", kNaN));
    const auto& gs = batch.grasp_state;
    const std::size_t n_gs = gs.t.size();
    out["grasp_state"] =
        py::dict(py::arg("t") = vector(gs.t, "int64"), py::arg("stamp") = vector(gs.stamp, "int64"),
                 py::arg("names") = vector(gs.names, "int32"),
                 py::arg("joint_names") = vector(gs.joint_names, "int32"),
                 py::arg("contact") = matrix(gs.contact, n_gs, gs.width, "bool", uint8_t{0}),
                 py::arg("force") = matrix(gs.force, n_gs, gs.width, "float64", kNaN),
                 py::arg("goal") = matrix(gs.goal, n_gs, gs.width, "float64", kNaN),
                 py::arg("force_closure") = vector(gs.force_closure, "bool"),
                 py::arg("outcome") = vector(gs.outcome, "uint8"));
    py::list raw;
    for (const RawMessage& m : batch.raw) {
      raw.append(py::make_tuple(
          m.connection, m.time,
          py::bytes(reinterpret_cast<const char*>(batch.raw_bytes.data() + m.at), m.size)));
    }
    out["raw"] = raw;
    return std::move(out);
  }

 private:
  static constexpr double kNaN = std::numeric_limits<double>::quiet_NaN();

  void* writable(py::object& array) const { return py::buffer(array).request(true).ptr; }

  template <typename T>
  py::object vector(const std::vector<T>& values, const char* dtype) const {
    py::object array = empty_(py::make_tuple(values.size()), dtype);
    if (!values.empty()) std::memcpy(writable(array), values.data(), values.size() * sizeof(T));
    return array;
  }

  template <typename T>
  py::object matrix(const Rows<T>& rows, std::size_t n, std::size_t width, const char* dtype,
                    T pad) const {
    if (n == 0) width = 0;
    py::object array = empty_(py::make_tuple(n, width), dtype);
    if (n != 0 && width != 0) rows.fill(static_cast<T*>(writable(array)), width, pad);
    return array;
  }

  std::unique_ptr<ColumnReader> reader_;
  std::mutex mutex_;
  py::object empty_;
  py::list name_sets_;
};

}  // namespace

PYBIND11_MODULE(_bag_columns, m) {
  m.doc() =
      "A ROS 1 bag's columnar topics (joint states, JTC state, tactile forces, grasp state) as "
      "batches of numpy columns, streamed chunk by chunk (Debian's rosbag_storage).";
  py::register_exception<BagFormatError>(m, "BagFormatError", PyExc_RuntimeError);
  py::class_<PyReader>(
      m, "Reader",
      "Reader(path, columns, raw, digests={}, start=None, stop=None, batch_messages=100000): "
      "columns maps kinds (joint_states, controller_state, tactile, grasp_state) to topics; raw "
      "lists topics returned as bytes; digests adds accepted md5sums per kind (this package's "
      "messages have none built in); [start, stop) in ns of bag time. Connections of a columnar "
      "topic with another type or md5sum come in raw. Raises BagFormatError (one line).")
      .def(py::init<const py::object&, const std::map<std::string, std::string>&,
                    const std::vector<std::string>&,
                    const std::map<std::string, std::vector<std::string>>&, std::optional<int64_t>,
                    std::optional<int64_t>, int64_t>(),
           py::arg("path"), py::arg("columns"), py::arg("raw"),
           py::arg("digests") = std::map<std::string, std::vector<std::string>>{},
           py::arg("start") = py::none(), py::arg("stop") = py::none(),
           py::arg("batch_messages") = 100000)
      .def_property_readonly("connections", &PyReader::connections,
                             "Every connection of the bag: dicts of id, topic, type, md5sum, "
                             "message_definition.")
      .def_property_readonly("time_range", &PyReader::timeRange,
                             "(first, last) message time in ns from the chunk infos, or None")
      .def_property_readonly("name_sets", &PyReader::nameSets,
                             "Every distinct name list seen so far; the batches' names columns "
                             "index it.")
      .def("next_batch", &PyReader::nextBatch,
           "The next batch (a dict of end, the four kinds' columns and raw), or None at the "
           "end.");
}
