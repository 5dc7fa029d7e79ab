#include "hjzones/contour.hpp"

namespace hjzones {

std::vector<Segment> contour(const Slice2D& s, double level) {
  std::vector<Segment> out;
  const double hx = s.axis_x.spacing(), hy = s.axis_y.spacing();
  // A periodic axis closes on itself: its last cell joins the last node to the first.
  const int cx = s.axis_x.periodic ? s.nx : s.nx - 1;
  const int cy = s.axis_y.periodic ? s.ny : s.ny - 1;
  auto v = [&](int i, int j) {
    return s.values[std::size_t(j % s.ny) * s.nx + (i % s.nx)] - level;
  };
  for (int j = 0; j < cy; ++j)
    for (int i = 0; i < cx; ++i) {
      // corners counter-clockwise: 0 (i, j), 1 (i+1, j), 2 (i+1, j+1), 3 (i, j+1)
      const double c[4] = {v(i, j), v(i + 1, j), v(i + 1, j + 1), v(i, j + 1)};
      const double px[4] = {0, 1, 1, 0}, py[4] = {0, 0, 1, 1};
      // crossing point on edge e (from corner e to corner e+1), in node units
      auto cross = [&](int e, double& x, double& y) {
        const int a = e, b = (e + 1) % 4;
        const double t = c[a] / (c[a] - c[b]);
        x = px[a] + t * (px[b] - px[a]);
        y = py[a] + t * (py[b] - py[a]);
      };
      int edges[4], n = 0;
      for (int e = 0; e < 4; ++e)
        if ((c[e] <= 0) != (c[(e + 1) % 4] <= 0)) edges[n++] = e;
      if (n == 0) continue;
      auto emit = [&](int e0, int e1) {
        double x0, y0, x1, y1;
        cross(e0, x0, y0);
        cross(e1, x1, y1);
        auto X = [&](double t) { return s.axis_x.coordinate(i) + t * hx; };
        auto Y = [&](double t) { return s.axis_y.coordinate(j) + t * hy; };
        out.push_back({X(x0), Y(y0), X(x1), Y(y1)});
      };
      if (n == 2) {
        emit(edges[0], edges[1]);
      } else {  // saddle: 4 crossings; pair them so the centre's side stays connected
        const bool centre_inside = (c[0] + c[1] + c[2] + c[3]) / 4 <= 0;
        const bool corner0_inside = c[0] <= 0;
        if (centre_inside == corner0_inside) {
          emit(0, 1), emit(2, 3);
        } else {
          emit(3, 0), emit(1, 2);
        }
      }
    }
  return out;
}

}  // namespace hjzones
