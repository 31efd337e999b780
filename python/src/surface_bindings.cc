// biomorph.Surface: the plugin's parametric surfaces (plugin/surfaces) for Python, so that tools
// such as the hand generator place bodies on contacts with the very charts the plugin integrates.
// Every quantity is in the surface frame S (plugin/surfaces/surface.h); the thesis's geometric
// parameters M, K, T are eqs. 1.39-1.41.
#include "python/src/bindings.h"

#include <memory>
#include <string>
#include <vector>

#include <pybind11/eigen.h>
#include <pybind11/stl.h>

#include "plugin/surfaces/surfaces.h"

namespace biomorph::python {

namespace py = pybind11;

void BindSurfaces(py::module_& m) {
  py::register_exception<SurfaceError>(m, "SurfaceError", PyExc_ValueError);
  py::class_<Surface, std::shared_ptr<Surface>>(m, "Surface", R"doc(
A parametric surface of biomorph's contact plugin, built by kind and parameters as the MJCF keys
surface*/params* do: plane [] or [half_u, half_v]; sphere [R]; cylinder [R] or [R, half_length];
ellipsoid [a, c] (spheroid, axis z); saddle [r_c, a, l]. Coordinates alpha = (u, v); every result
is in the surface frame S.

    s = biomorph.Surface("sphere", [0.028])
    s.gauss_frame((0.3, -0.2))   # (R_SC (3, 3) columns x, y, n; p_SC (3,))
)doc")
      .def(py::init([](const std::string& kind, const std::vector<double>& params) {
             return std::shared_ptr<Surface>(MakeSurface(kind, params));
           }),
           py::arg("kind"), py::arg("params"), "Surface(kind, params); SurfaceError names a bad kind or value")
      .def_property_readonly("kind", &Surface::Kind, "'plane', 'sphere', 'cylinder', 'ellipsoid' or 'saddle'")
      .def(
          "point", [](const Surface& s, const Vec2& alpha) { return s.Point(alpha); }, py::arg("alpha"),
          "(3,) the chart point c(alpha), S frame (m)")
      .def(
          "normal", [](const Surface& s, const Vec2& alpha) { return s.Normal(alpha); }, py::arg("alpha"),
          "(3,) the outward unit normal n(alpha), S frame")
      .def(
          "chart",
          [](const Surface& s, const Vec2& alpha) {
            const ChartDerivatives c = s.Chart(alpha);
            py::dict out;
            out["c"] = c.c;
            out["c_u"] = c.c_u;
            out["c_v"] = c.c_v;
            out["c_uu"] = c.c_uu;
            out["c_uv"] = c.c_uv;
            out["c_vv"] = c.c_vv;
            return out;
          },
          py::arg("alpha"), "dict of (3,) arrays: the chart c and its partial derivatives c_u ... c_vv at alpha")
      .def(
          "gauss_frame",
          [](const Surface& s, const Vec2& alpha) {
            const SurfaceGeometry g = s.Geometry(alpha);
            return py::make_tuple(Mat3(g.gauss_frame), Vec3(g.point));
          },
          py::arg("alpha"), "(R_SC, p_SC): the Gauss frame C at alpha (eq. 1.40), columns c_u/|c_u|, c_v/|c_v|, n")
      .def(
          "metric", [](const Surface& s, const Vec2& alpha) { return Mat2(s.Geometry(alpha).metric); },
          py::arg("alpha"), "(2, 2) M = diag(|c_u|, |c_v|) (eq. 1.39)")
      .def(
          "curvature", [](const Surface& s, const Vec2& alpha) { return Mat2(s.Geometry(alpha).curvature); },
          py::arg("alpha"), "(2, 2) K (eq. 1.41), convex positive: a sphere of radius R has I/R")
      .def(
          "torsion", [](const Surface& s, const Vec2& alpha) { return Vec2(s.Geometry(alpha).torsion.transpose()); },
          py::arg("alpha"), "(2,) T (eq. 1.39)")
      .def(
          "project", [](const Surface& s, const Vec3& p_S, const Vec2& guess) { return s.Project(p_S, guess); },
          py::arg("p_S"), py::arg("alpha_guess"), "(2,) chart coordinates of the surface point nearest p_S")
      .def(
          "domain",
          [](const Surface& s) {
            const ChartDomain d = s.Domain();
            return py::make_tuple(Vec2(d.lower), Vec2(d.upper), d.u_periodic);
          },
          "(lower (2,), upper (2,), u_periodic): the chart's regular rectangle")
      .def(
          "regularity", [](const Surface& s, const Vec2& alpha) { return s.Regularity(alpha); }, py::arg("alpha"),
          "how far alpha is from the chart's singular points, in [0, 1]: cos(latitude) on a sphere, cos(conformal "
          "latitude) on an ellipsoid (the latitude on the unit sphere of its atlas), 1 for a chart regular everywhere")
      .def_property_readonly(
          "alternative_charts",
          [](const Surface& s) {
            std::vector<std::shared_ptr<Surface>> charts;
            for (const std::shared_ptr<const Surface>& chart : s.AlternativeCharts()) {
              charts.push_back(std::const_pointer_cast<Surface>(chart));
            }
            return charts;
          },
          "the atlas: further charts of the same surface in the same frame S, regular where this one is not (the "
          "plugin moves a contact point there near a singular point): the sphere's own chart turned, the ellipsoid's "
          "conformal chart (poles on S's x axis); [] for plane, cylinder, saddle")
      .def("__repr__", [](const Surface& s) { return "Surface('" + s.Kind() + "')"; });
}

}  // namespace biomorph::python
