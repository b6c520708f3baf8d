// SPDX-License-Identifier: Apache-2.0
// meshsimp._meshsimp: the C++ facade (include/meshsimp/meshsimp.h) on numpy
// arrays. The arrays are copied in with the GIL held, the work runs with it
// released, the progress callback takes it back (and lets Ctrl-C stop a run).
// meshsimp/__init__.py is the documented surface (docs/api.md).
#include <pybind11/functional.h>
#include <pybind11/numpy.h>
#include <pybind11/pybind11.h>
#include <pybind11/stl.h>

#include <cstdint>
#include <memory>
#include <string>

#include "meshsimp/meshsimp.h"

namespace py = pybind11;
using namespace py::literals;

namespace {

py::array_t<double> as_points(const py::handle& V, const char* name) {
  auto a = py::array_t<double, py::array::c_style | py::array::forcecast>::ensure(V);
  if (!a) throw py::type_error(std::string(name) + " must be an array of positions");
  if (a.ndim() != 2 || a.shape(1) != 3) {
    std::string shape;
    for (py::ssize_t k = 0; k < a.ndim(); ++k) shape += (k ? ", " : "") + std::to_string(a.shape(k));
    throw py::value_error(std::string(name) + " must have shape (n, 3), got (" + shape + ")");
  }
  return a;
}

meshsimp::Mesh to_mesh(const py::handle& V, const py::handle& F, const char* v_name, const char* f_name) {
  const py::array_t<double> points = as_points(V, v_name);
  const py::array F_array = py::array::ensure(F);
  if (!F_array || (F_array.dtype().kind() != 'i' && F_array.dtype().kind() != 'u'))
    throw py::type_error(std::string(f_name) + " must be an integer array of vertex indices (int32 or int64)");
  auto tri = py::array_t<std::int64_t, py::array::c_style | py::array::forcecast>::ensure(F_array);
  if (tri.ndim() != 2 || tri.shape(1) != 3)
    throw py::value_error(std::string(f_name) + " must have shape (m, 3)");
  meshsimp::Mesh mesh;
  mesh.positions.assign(points.data(), points.data() + points.size());
  mesh.triangles.resize(tri.size());
  const std::int64_t* t = tri.data();
  const auto n = static_cast<std::int64_t>(points.shape(0));
  for (py::ssize_t k = 0; k < tri.size(); ++k) {
    if (t[k] < 0 || t[k] >= n)
      throw meshsimp::InputError("mesh arrays: triangle " + std::to_string(k / 3) +
                                 " (counting from 0) refers to vertex " + std::to_string(t[k]) +
                                 " but the mesh has only " + std::to_string(n) + " vertices");
    mesh.triangles[k] = static_cast<std::uint32_t>(t[k]);
  }
  return mesh;
}

py::tuple to_arrays(meshsimp::Mesh&& mesh) {
  const auto nv = static_cast<py::ssize_t>(mesh.vertex_count()), nf = static_cast<py::ssize_t>(mesh.face_count());
  py::array_t<double> V({nv, py::ssize_t(3)});
  std::copy(mesh.positions.begin(), mesh.positions.end(), V.mutable_data());
  py::array_t<std::int64_t> F({nf, py::ssize_t(3)});
  std::copy(mesh.triangles.begin(), mesh.triangles.end(), F.mutable_data());
  return py::make_tuple(V, F);
}

py::dict repairs_dict(const meshsimp::Repairs& r) {
  return py::dict("polygons_triangulated"_a = r.polygons_triangulated,
                  "degenerate_faces_dropped"_a = r.degenerate_faces_dropped,
                  "duplicate_faces_dropped"_a = r.duplicate_faces_dropped, "faces_reoriented"_a = r.faces_reoriented,
                  "nonmanifold_faces_split"_a = r.nonmanifold_faces_split,
                  "unreferenced_vertices_removed"_a = r.unreferenced_vertices_removed);
}

// The keys of `meshsimp measure --json`.
py::dict distance_dict(const meshsimp::Distance& d) {
  return py::dict("forward"_a = py::dict("max"_a = d.forward_max, "mean"_a = d.forward_mean, "rms"_a = d.forward_rms),
                  "backward"_a =
                      py::dict("max"_a = d.backward_max, "mean"_a = d.backward_mean, "rms"_a = d.backward_rms),
                  "hausdorff"_a = d.hausdorff, "rms"_a = d.rms, "max_rms"_a = d.max_rms, "mean"_a = d.mean,
                  "bbox_diagonal"_a = d.bbox_diagonal, "quadratic_error"_a = d.quadratic_error);
}

// The keys of `meshsimp simplify --report` (without the paths).
py::dict report_dict(const meshsimp::Report& r, const meshsimp::Options& o) {
  py::dict d("input"_a = py::dict("vertices"_a = r.input_vertices, "faces"_a = r.input_faces),
             "output"_a = py::dict("vertices"_a = r.vertices, "faces"_a = r.faces), "metric"_a = o.metric,
             "preset"_a = r.preset, "optimize_placement"_a = o.optimize_placement, "qem_until"_a = r.qem_until,
             "fit"_a = r.fit, "flip_rounds"_a = r.flip_rounds, "flips"_a = r.flips, "fit_seconds"_a = r.fit_seconds, "collapses"_a = r.collapses,
             "rejected_candidates"_a = r.rejected_candidates, "estimated_rms"_a = r.estimated_rms,
             "stop_reason"_a = r.stop_reason, "target_reached"_a = r.target_reached, "refused"_a = r.refused,
             "seconds"_a = r.seconds, "repairs"_a = repairs_dict(r.repairs),
             "version"_a = meshsimp::version());
  if (r.distance) d["distance"] = distance_dict(*r.distance);
  return d;
}

// Options from keyword arguments (meshsimp/__init__.py names and checks them).
meshsimp::Options to_options(const py::dict& kw, const py::object& progress) {
  meshsimp::Options o;
  for (const auto& item : kw) {
    const std::string key = py::str(item.first);
    const py::handle value = item.second;
    if (value.is_none()) continue;
    if (key == "metric") o.metric = value.cast<std::string>();
    else if (key == "vertices") o.vertices = value.cast<std::size_t>();
    else if (key == "faces") o.faces = value.cast<std::size_t>();
    else if (key == "ratio") o.ratio = value.cast<double>();
    else if (key == "max_error") o.max_error = py::str(value);
    else if (key == "max_deviation") o.max_deviation = py::str(value);
    else if (key == "preset") o.preset = value.cast<std::string>();
    else if (key == "optimize_placement") o.optimize_placement = value.cast<int>();
    else if (key == "min_subdivision") o.min_subdivision = value.cast<int>();
    else if (key == "max_subdivision") o.max_subdivision = value.cast<int>();
    else if (key == "fit") o.fit = value.cast<int>();
    else if (key == "qem_until") o.qem_until = value.cast<double>();
    else if (key == "flip_rounds") o.flip_rounds = value.cast<int>();
    else if (key == "threads") o.threads = value.cast<int>();
    else if (key == "measure") o.measure = value.cast<bool>();
    else if (key == "attribute_weight") o.attribute_weight = value.cast<std::string>();
    else throw py::type_error("unexpected option '" + key + "'");
  }
  // Called from the engine's loop without the GIL: take it only when the
  // fraction moved by 1% (the loop calls often), check for Ctrl-C, call the
  // user's function. A Python exception travels up through the engine as
  // error_already_set and is raised again once the GIL is back.
  // The callable is shared, not copied: copies of the std::function are made
  // and dropped without the GIL, and only the last owner (with it) decrefs.
  std::shared_ptr<py::object> callback(new py::object(progress), [](py::object* p) {
    py::gil_scoped_acquire gil;
    delete p;
  });
  auto last = std::make_shared<double>(-1.0);
  o.progress = [callback, last](double fraction) {
    if (fraction < 1.0 && fraction - *last < 0.01) return;
    *last = fraction;
    py::gil_scoped_acquire gil;
    if (PyErr_CheckSignals() != 0) throw py::error_already_set();
    if (!callback->is_none()) (*callback)(fraction);
  };
  return o;
}

}  // namespace

PYBIND11_MODULE(_meshsimp, m) {
  m.doc() = "meshsimp's C++ facade; use the meshsimp package";
  m.attr("__version__") = meshsimp::version();
  // Subclasses of the built-in kinds, so `except ValueError` / `except OSError` still work.
  py::register_exception<meshsimp::OptionError>(m, "OptionError", PyExc_ValueError);
  py::register_exception<meshsimp::InputError>(m, "InputError", PyExc_ValueError);
  py::register_exception<meshsimp::OutputError>(m, "OutputError", PyExc_OSError);

  m.def("read", [](const std::string& path) {
    meshsimp::Repairs repairs;
    meshsimp::Mesh mesh;
    {
      py::gil_scoped_release release;
      mesh = meshsimp::read(path, &repairs);
    }
    py::tuple arrays = to_arrays(std::move(mesh));
    return py::make_tuple(arrays[0], arrays[1], repairs_dict(repairs));
  });
  m.def("write", [](const std::string& path, const py::handle& V, const py::handle& F) {
    const meshsimp::Mesh mesh = to_mesh(V, F, "V", "F");
    py::gil_scoped_release release;
    meshsimp::write(mesh, path);
  });
  m.def("simplify", [](const py::handle& V, const py::handle& F, const py::object& progress, const py::dict& kw) {
    const meshsimp::Mesh mesh = to_mesh(V, F, "V", "F");
    const meshsimp::Options options = to_options(kw, progress);
    meshsimp::Simplified out;
    {
      py::gil_scoped_release release;
      out = meshsimp::simplify(mesh, options);
    }
    py::tuple arrays = to_arrays(std::move(out.mesh));
    return py::make_tuple(arrays[0], arrays[1], report_dict(out.report, options));
  });
  m.def("simplify_file", [](const std::string& input, const std::string& output, const py::object& progress,
                            const py::dict& kw) {
    const meshsimp::Options options = to_options(kw, progress);
    meshsimp::Report report;
    {
      py::gil_scoped_release release;
      report = meshsimp::simplify_file(input, output, options);
    }
    return report_dict(report, options);
  });
  m.def("measure", [](const py::handle& V1, const py::handle& F1, const py::handle& V2, const py::handle& F2,
                      std::size_t samples, std::uint64_t seed) {
    const meshsimp::Mesh a = to_mesh(V1, F1, "V1", "F1"), b = to_mesh(V2, F2, "V2", "F2");
    meshsimp::Distance d;
    {
      py::gil_scoped_release release;
      d = meshsimp::measure(a, b, samples, seed);
    }
    return distance_dict(d);
  });
  m.def("run_job", [](const std::string& input, const std::string& job_dir, const std::string& output,
                      std::size_t region_faces, const py::object& progress, const py::dict& kw) {
    const meshsimp::Options options = to_options(kw, progress);
    meshsimp::JobReport r;
    {
      py::gil_scoped_release release;
      r = meshsimp::run_job(input, job_dir, output, options, region_faces);
    }
    return py::dict("input"_a = py::dict("vertices"_a = r.input_vertices, "faces"_a = r.input_faces),
                    "output"_a = py::dict("vertices"_a = r.vertices, "faces"_a = r.faces), "regions"_a = r.regions,
                    "regions_computed"_a = r.regions_computed, "regions_already_done"_a = r.regions_already_done,
                    "estimated_rms"_a = r.estimated_rms, "stop_reason"_a = r.stop_reason,
                    "target_reached"_a = r.target_reached, "refused"_a = r.refused);
  });
}
