#include "python/numpy_arrays.hpp"

#include <stdexcept>

namespace imurig::python {

py::array_t<double> new_array(std::size_t rows, std::size_t cols) {
  if (cols == 0) return py::array_t<double>(static_cast<py::ssize_t>(rows));
  return py::array_t<double>({static_cast<py::ssize_t>(rows), static_cast<py::ssize_t>(cols)});
}

std::vector<TriadSample> triads_from_arrays(const DoubleArray& t_s, const DoubleArray& values,
                                            const std::string& sensor) {
  if (t_s.ndim() != 1) throw py::value_error(sensor + "_t_s: expected a 1-D array of times in s");
  if (values.ndim() != 2 || values.shape(1) != 3 || values.shape(0) != t_s.shape(0)) {
    throw py::value_error(sensor + ": expected an array of shape (" + std::to_string(t_s.shape(0)) +
                          ", 3) matching " + sensor + "_t_s");
  }
  const auto t = t_s.unchecked<1>();
  const auto v = values.unchecked<2>();
  std::vector<TriadSample> out(static_cast<std::size_t>(t_s.shape(0)));
  for (py::ssize_t i = 0; i < t_s.shape(0); ++i) {
    TriadSample& s = out[static_cast<std::size_t>(i)];
    s.t_ns = s_to_ns(t(i));
    s.v = Vec3(v(i, 0), v(i, 1), v(i, 2));
  }
  return out;
}

ImuRecording recording_from_arrays(const DoubleArray& gyr_t_s, const DoubleArray& gyr,
                                   const DoubleArray& acc_t_s, const DoubleArray& acc,
                                   const py::object& mag_t_s, const py::object& mag) {
  ImuRecording r;
  r.gyr = triads_from_arrays(gyr_t_s, gyr, "gyr");
  r.acc = triads_from_arrays(acc_t_s, acc, "acc");
  if (mag_t_s.is_none() != mag.is_none()) {
    throw py::value_error("mag_t_s and mag: give both or neither");
  }
  if (!mag.is_none()) {
    r.mag = triads_from_arrays(mag_t_s.cast<DoubleArray>(), mag.cast<DoubleArray>(), "mag");
  }
  return r;
}

namespace {

void put_stream(py::dict& out, const char* name, std::span<const TriadSample> samples) {
  py::array_t<double> t = new_array(samples.size());
  py::array_t<double> v = new_array(samples.size(), 3);
  auto tw = t.mutable_unchecked<1>();
  auto vw = v.mutable_unchecked<2>();
  for (std::size_t i = 0; i < samples.size(); ++i) {
    const auto k = static_cast<py::ssize_t>(i);
    tw(k) = seconds_of(samples[i].t_ns);
    for (int a = 0; a < 3; ++a) vw(k, a) = samples[i].v[a];
  }
  out[(std::string(name) + "_t_s").c_str()] = t;
  out[name] = v;
}

}  // namespace

py::dict recording_to_dict(const ImuRecording& recording) {
  py::dict out;
  put_stream(out, "gyr", recording.gyr);
  put_stream(out, "acc", recording.acc);
  put_stream(out, "mag", recording.mag);
  return out;
}

py::dict estimates_to_dict(std::span<const est::EstimateSample> estimates) {
  const std::size_t n = estimates.size();
  py::array_t<double> t_s = new_array(n);
  py::array_t<std::int64_t> t_ns(static_cast<py::ssize_t>(n));
  py::array_t<double> q = new_array(n, 4);
  py::array_t<double> bias = new_array(n, 3);
  py::array_t<std::uint32_t> flags(static_cast<py::ssize_t>(n));
  auto tw = t_s.mutable_unchecked<1>();
  auto nw = t_ns.mutable_unchecked<1>();
  auto qw = q.mutable_unchecked<2>();
  auto bw = bias.mutable_unchecked<2>();
  auto fw = flags.mutable_unchecked<1>();
  for (std::size_t i = 0; i < n; ++i) {
    const auto k = static_cast<py::ssize_t>(i);
    const est::EstimateSample& e = estimates[i];
    tw(k) = seconds_of(e.t_ns);
    nw(k) = e.t_ns;
    qw(k, 0) = e.q_wb.w();
    qw(k, 1) = e.q_wb.x();
    qw(k, 2) = e.q_wb.y();
    qw(k, 3) = e.q_wb.z();
    for (int a = 0; a < 3; ++a) bw(k, a) = e.gyro_bias[a];
    fw(k) = e.flags;
  }
  py::dict out;
  out["t_s"] = t_s;
  out["t_ns"] = t_ns;
  out["q_wb"] = q;
  out["gyro_bias"] = bias;
  out["flags"] = flags;
  return out;
}

std::vector<est::EstimateSample> estimates_from_arrays(const DoubleArray& t_s,
                                                       const DoubleArray& q_wb) {
  if (t_s.ndim() != 1 || q_wb.ndim() != 2 || q_wb.shape(1) != 4 || q_wb.shape(0) != t_s.shape(0)) {
    throw py::value_error("expected t_s of shape (n,) and q_wb of shape (n, 4) (w, x, y, z)");
  }
  const auto t = t_s.unchecked<1>();
  const auto q = q_wb.unchecked<2>();
  std::vector<est::EstimateSample> out(static_cast<std::size_t>(t_s.shape(0)));
  for (py::ssize_t i = 0; i < t_s.shape(0); ++i) {
    est::EstimateSample& e = out[static_cast<std::size_t>(i)];
    e.t_ns = s_to_ns(t(i));
    e.q_wb = Quat(q(i, 0), q(i, 1), q(i, 2), q(i, 3));
  }
  return out;
}

py::object json_value(const std::string& json_text) {
  return py::module_::import("json").attr("loads")(json_text);
}

}  // namespace imurig::python
