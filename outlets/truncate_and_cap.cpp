#include "outlets/truncate_and_cap.h"

#include <omp.h>

#include <algorithm>
#include <cmath>
#include <future>
#include <map>
#include <sstream>

#include "checks/self_intersection.h"
#include "core/errors.h"
#include "core/format.h"
#include "core/geometry.h"
#include "core/log.h"
#include "core/orientation.h"

namespace arbor {
namespace {

std::string fmt_deg(double a) {
  std::ostringstream os;
  os.precision(3);
  os << a;
  return os.str();
}

// The position in a message "... near (x, y, z) ..." or "... at vertex v (x, y, z)": the
// last parenthesised triple, if any.
bool point_in_message(const std::string& msg, Vec3* where) {
  const size_t b = msg.rfind(')');
  if (b == std::string::npos) return false;
  const size_t a = msg.rfind('(', b);
  if (a == std::string::npos) return false;
  std::istringstream is(msg.substr(a + 1, b - a - 1));
  char c1 = 0, c2 = 0;
  Vec3 x;
  if (!(is >> x.x() >> c1 >> x.y() >> c2 >> x.z()) || c1 != ',' || c2 != ',') return false;
  *where = x;
  return true;
}

// The planes tried for one cut: the cut as given, then each shift, then without the band,
// then moved retry_far_shift radii, then (wall_angle_as_input) the cut as given once more,
// its rim held to the input's wall.
struct Variants {
  const CappingParams& p;
  // Each try's index, -1 when it is not made; each follows the last one made before it.
  int shifts() const { return static_cast<int>(p.retry_shifts.size()); }
  int without_band() const { return p.retry_without_band ? shifts() + 1 : -1; }
  int far() const { return p.retry_far_shift != 0 ? std::max(shifts(), without_band()) + 1 : -1; }
  int held() const {
    return p.wall_angle_as_input ? std::max({shifts(), without_band(), far()}) + 1 : -1;
  }
  int count() const { return std::max({shifts(), without_band(), far(), held()}) + 1; }
  bool held_to_input(int v) const { return v == held(); }
  CutPlane plane(const CutPlane& c, int v, double* shift) const {
    CutPlane out = c;
    out.normal.normalize();
    *shift = 0.0;
    const bool moved = (v >= 1 && v <= shifts()) || v == far();
    if (moved) {
      const double s = v == far() ? p.retry_far_shift : p.retry_shifts[v - 1];
      *shift = (c.may_move_out ? s : -std::abs(s)) * c.radius;
      out.point += *shift * out.normal;
    } else if (v == without_band()) {
      out.improve_band = false;
    }
    return out;
  }
};

// One truncate → cap → check pass over the active cuts.
struct Pass {
  CutResult cut;                              // truncation
  TriMesh mesh;                               // cut.mesh with the caps that could be made
  std::vector<int32_t> cap_first;             // per rim: its first cap triangle (-1: no cap)
  std::vector<double> cap_angle, wall_angle;  // per rim
  std::map<int32_t, double> held_to_input;    // rim -> the input's angle it was held to
  std::vector<std::string> failure;           // per active cut: "" = fine
  Topology topo;                              // of `mesh`, when it could be built
};

void check_parameters(const CappingParams& p) {
  if (!(p.min_cap_angle_deg >= 0.0 && p.min_cap_angle_deg < 60.0) ||
      !(p.min_wall_angle_deg >= 0.0 && p.min_wall_angle_deg < 60.0))
    throw InvalidInput(
        "truncate_and_cap: min_cap_angle_deg and min_wall_angle_deg must be in [0, 60), got " +
        std::to_string(p.min_cap_angle_deg) + " and " + std::to_string(p.min_wall_angle_deg));
  std::vector<double> shifts = p.retry_shifts;
  shifts.push_back(p.retry_far_shift);
  for (double s : shifts)
    if (!std::isfinite(s) || std::abs(s) > 10.0)
      throw InvalidInput(
          "truncate_and_cap: a retry shift must be finite and within 10 radii, got " +
          std::to_string(s));
}

}  // namespace

std::string RejectedCut::message() const {
  std::ostringstream os;
  os << "cut " << cut << " at " << format_point(center) << " (radius " << radius
     << ") left uncut: " << reason;
  if (tries > 1) os << " (" << tries << " planes tried)";
  return os.str();
}

std::vector<int32_t> existing_cap_labels(const TriMesh& mesh) {
  std::vector<int32_t> labels;
  for (int32_t l : mesh.face_labels)
    if (l >= 2) labels.push_back(l);
  std::sort(labels.begin(), labels.end());
  labels.erase(std::unique(labels.begin(), labels.end()), labels.end());
  return labels;
}

CappedSurface truncate_and_cap(const TriMesh& closed, const Topology& topo,
                               const std::vector<CutPlane>& cuts, std::optional<Vec3> inlet,
                               const CappingParams& p) {
  check_parameters(p);
  StageLog stage("truncation and capping");
  CappedSurface res;
  const Variants variants{p};
  const int32_t nc = static_cast<int32_t>(cuts.size());
  std::vector<int> tries(nc, 0);  // variant of the current try
  std::vector<char> active(nc, 1);
  std::vector<std::string> first_reason(nc);
  std::vector<double> shift(nc, 0.0);
  const bool side_by_side = omp_get_max_threads() > 1;
  Pass pass;
  for (;;) {
    ++res.passes;
    // The active cuts, each at its current try.
    std::vector<CutPlane> now;
    std::vector<int32_t> index;  // now[j] is input cut index[j]
    for (int32_t k = 0; k < nc; ++k)
      if (active[k]) {
        now.push_back(variants.plane(cuts[k], tries[k], &shift[k]));
        index.push_back(k);
      }
    const int32_t na = static_cast<int32_t>(now.size());
    pass = Pass();
    pass.failure.assign(na, "");
    auto fail = [&](int32_t j, const std::string& why) {
      if (pass.failure[j].empty()) pass.failure[j] = why;
    };
    Stopwatch clock;
    pass.cut = truncate_surface(closed, topo, now, p.truncate);
    res.seconds_truncation += clock.seconds();
    for (size_t i = 0; i < pass.cut.rejected_index.size(); ++i)
      fail(pass.cut.rejected_index[i], pass.cut.rejected_reason[i]);

    // Caps, one at a time: a rim that cannot be capped fails alone.
    clock.restart();
    const CutResult& cut = pass.cut;
    const int32_t nr = static_cast<int32_t>(cut.rims.size());
    const int32_t n_wall = cut.mesh.num_triangles();
    pass.mesh = cut.mesh;
    TriMesh& mesh = pass.mesh;
    if (mesh.face_labels.empty()) mesh.face_labels.assign(mesh.triangles.size(), 1);
    std::vector<int32_t> rim_of(cut.mesh.points.size(), -1);
    for (int32_t a = 0; a < nr; ++a)
      for (int32_t v : cut.rims[a]) rim_of[v] = a;
    pass.cap_first.assign(nr, -1);
    pass.cap_angle.assign(nr, 180.0);
    pass.wall_angle.assign(nr, 180.0);
    for (int32_t a = 0; a < nr; ++a) {
      const int32_t j = cut.accepted[a];
      CutPlane plane = now[j];
      plane.normal.normalize();
      RimCap cap;
      try {
        cap = triangulate_rim(mesh.points, cut.rims[a], plane, mesh.num_vertices(), p.cap,
                              "cap of cut " + std::to_string(index[j]));
      } catch (const std::exception& e) {
        fail(j, std::string("the rim cannot be capped: ") + e.what());
        continue;
      }
      pass.cap_first[a] = mesh.num_triangles();
      mesh.points.insert(mesh.points.end(), cap.points.begin(), cap.points.end());
      for (const Tri& f : cap.triangles) {
        mesh.triangles.push_back(f);
        mesh.face_labels.push_back(-1 - a);  // provisional, distinct from the wall
        pass.cap_angle[a] =
            std::min(pass.cap_angle[a], min_triangle_angle_deg(mesh, mesh.num_triangles() - 1));
      }
    }
    res.seconds_capping += clock.seconds();

    // Quality next to each rim, and the focus of the crossing test: the caps and every wall
    // triangle the truncation made or moved (a band remeshed next to a rim can reach
    // through a nearby wall: coarse_extreme seed 7).
    clock.restart();
    std::vector<char> focus(mesh.triangles.size(), 0);
    for (int32_t t = 0; t < mesh.num_triangles(); ++t) {
      if (t >= n_wall) {
        focus[t] = 1;
        continue;
      }
      focus[t] = cut.changed[t];
      const Tri& f = mesh.triangles[t];
      const int32_t a = std::max({rim_of[f[0]], rim_of[f[1]], rim_of[f[2]]});
      if (a < 0) continue;
      focus[t] = 1;
      pass.wall_angle[a] = std::min(pass.wall_angle[a], min_triangle_angle_deg(mesh, t));
    }
    // The input as it is next to each rim: the unchanged wall triangles at the corners of
    // the rim's remeshed band (just beyond what the cut changed). On a cut's last try, where
    // they are already worse than min_wall_angle_deg (a decimated trunk of needles), the
    // rim is held to them.
    std::vector<double> input_angle(nr, 180.0);
    bool any_held = false;
    for (int32_t a = 0; a < nr; ++a)
      any_held = any_held || variants.held_to_input(tries[index[cut.accepted[a]]]);
    if (any_held) {
      // The rim's vertices, then those of the changed triangles reached from them (the
      // remeshed band), then the unchanged triangles at their corners.
      std::vector<int32_t> near_rim(rim_of.begin(), rim_of.end());
      near_rim.resize(mesh.points.size(), -1);
      std::vector<int32_t> changed_wall;
      for (int32_t t = 0; t < n_wall; ++t)
        if (cut.changed[t]) changed_wall.push_back(t);
      for (int sweep = 0; sweep < 8; ++sweep) {
        bool grew = false;
        for (int32_t t : changed_wall) {
          const Tri& f = mesh.triangles[t];
          const int32_t a = std::max({near_rim[f[0]], near_rim[f[1]], near_rim[f[2]]});
          if (a < 0) continue;
          for (int32_t v : f)
            if (near_rim[v] < 0) near_rim[v] = a, grew = true;
        }
        if (!grew) break;
      }
      for (int32_t t = 0; t < n_wall; ++t) {
        if (cut.changed[t]) continue;
        const Tri& f = mesh.triangles[t];
        const int32_t a = std::max({near_rim[f[0]], near_rim[f[1]], near_rim[f[2]]});
        if (a >= 0) input_angle[a] = std::min(input_angle[a], min_triangle_angle_deg(mesh, t));
      }
    }
    for (int32_t a = 0; a < nr; ++a) {
      if (pass.cap_first[a] < 0) continue;
      const int32_t j = cut.accepted[a];
      if (pass.cap_angle[a] < p.min_cap_angle_deg)
        fail(j, "a cap triangle has an angle of " + fmt_deg(pass.cap_angle[a]) + " deg (< " +
                    fmt_deg(p.min_cap_angle_deg) + ")");
      const bool held = variants.held_to_input(tries[index[j]]);
      if (pass.wall_angle[a] < p.min_wall_angle_deg &&
          !(held && pass.wall_angle[a] >= input_angle[a]))
        fail(j, "a wall triangle at the rim has an angle of " + fmt_deg(pass.wall_angle[a]) +
                    " deg (< " + fmt_deg(p.min_wall_angle_deg) + ")");
      else if (pass.wall_angle[a] < p.min_wall_angle_deg)
        pass.held_to_input[a] = input_angle[a];
    }
    // The rim (hence cut) a triangle belongs to: its cap, or a rim vertex it touches; -1
    // for neither.
    auto owner = [&](int32_t t) -> int32_t {
      if (t >= n_wall) return -1 - mesh.face_labels[t];
      const Tri& f = mesh.triangles[t];
      return std::max({rim_of[f[0]], rim_of[f[1]], rim_of[f[2]]});
    };
    auto nearest_rim = [&](const Vec3& x) {
      int32_t best = -1;
      double bd = 1e300;
      for (int32_t a = 0; a < nr; ++a) {
        const double d = (now[cut.accepted[a]].point - x).squaredNorm();
        if (d < bd) bd = d, best = a;
      }
      return best;
    };
    // The crossing test runs beside the topology checks when threads allow; the future's
    // destructor waits, so no exit path leaves it running.
    std::future<std::vector<TrianglePair>> crossings =
        std::async(side_by_side ? std::launch::async : std::launch::deferred,
                   [&] { return find_self_intersections_near(mesh, focus, "the capped surface"); });
    Topology& t2 = pass.topo;
    bool topology_ok = true;
    try {
      t2 = build_topology(mesh);
    } catch (const std::exception& e) {
      topology_ok = false;
      Vec3 where;
      const int32_t a = point_in_message(e.what(), &where) ? nearest_rim(where) : -1;
      if (a < 0) throw StageError(std::string("truncate_and_cap: the capped surface: ") + e.what());
      fail(cut.accepted[a], std::string("the capped surface is not manifold there: ") + e.what());
    }
    if (topology_ok) {
      // Border edges are expected only where a cap could not be made.
      for (size_t h = 0; h < t2.opposite.size(); ++h) {
        if (t2.opposite[h] >= 0) continue;
        const int32_t v = he_origin(mesh, static_cast<int32_t>(h));
        const int32_t a = v < static_cast<int32_t>(rim_of.size()) ? rim_of[v] : -1;
        if (a >= 0 && pass.cap_first[a] < 0) continue;
        const int32_t b = a >= 0 ? a : nearest_rim(mesh.points[v]);
        if (b < 0)
          throw StageError("truncate_and_cap: the capped surface is open at vertex " +
                           std::to_string(v) + " " + format_point(mesh.points[v]));
        fail(cut.accepted[b], "the capped surface is open at " + format_point(mesh.points[v]));
      }
    }
    // A surface that is not manifold has no crossing test (it throws): its cut has failed
    // above, or (a vertex the topology check lets pass) fails now, at the triangle named,
    // and is tried again.
    std::vector<TrianglePair> crossing_pairs;
    try {
      crossing_pairs = crossings.get();
    } catch (const InvalidInput& e) {
      if (topology_ok) {
        Vec3 where;
        const int32_t a = point_in_message(e.what(), &where) ? nearest_rim(where) : -1;
        if (a < 0) throw StageError(std::string("truncate_and_cap: ") + e.what());
        fail(cut.accepted[a], std::string("the capped surface is not manifold there: ") + e.what());
      }
    }
    for (const TrianglePair& pr : crossing_pairs) {
      int32_t a = owner(pr.first);
      if (a < 0) a = owner(pr.second);
      SelfIntersection si;
      si.found = true;
      si.triangle_a = pr.first, si.triangle_b = pr.second;
      const Tri& f = mesh.triangles[pr.first];
      si.where = (mesh.points[f[0]] + mesh.points[f[1]] + mesh.points[f[2]]) / 3.0;
      if (a < 0) a = nearest_rim(si.where);
      if (a < 0)
        throw StageError("truncate_and_cap: " +
                         describe_self_intersection(si, "the capped surface"));
      const int32_t b = pr.first == pr.second ? a : owner(pr.second);
      const std::string why =
          pr.first == pr.second
              ? "a triangle next to the cap is degenerate at " + format_point(si.where)
              : "the cap or the wall at its rim crosses the surface near " + format_point(si.where);
      fail(cut.accepted[a], why);
      if (b >= 0 && b != a) fail(cut.accepted[b], why);
    }
    res.seconds_checks += clock.seconds();

    // Failed cuts: next try, or left out.
    bool any = false;
    for (int32_t j = 0; j < na; ++j) {
      if (pass.failure[j].empty()) continue;
      any = true;
      const int32_t k = index[j];
      if (first_reason[k].empty()) first_reason[k] = pass.failure[j];
      log_detail("  cut " + std::to_string(k) + " at " + format_point(now[j].point) + ", try " +
                 std::to_string(tries[k] + 1) + ": " + pass.failure[j]);
      if (++tries[k] >= variants.count()) {
        active[k] = 0;
        RejectedCut r;
        r.cut = k;
        r.center = cuts[k].point;
        r.radius = cuts[k].radius;
        r.reason = first_reason[k];
        r.tries = tries[k];
        res.rejected.push_back(r);
      }
    }
    if (!any) break;
  }
  std::sort(res.rejected.begin(), res.rejected.end(),
            [](const RejectedCut& a, const RejectedCut& b) { return a.cut < b.cut; });

  // The last pass made every active cut: measure, label, report.
  Stopwatch clock;
  TriMesh& mesh = pass.mesh;
  const int32_t nr = static_cast<int32_t>(pass.cut.rims.size());
  if (!is_outward(mesh, pass.topo))
    throw StageError("truncate_and_cap: the capped surface is not oriented outward (" +
                     std::to_string(signed_volume(mesh)) + " signed volume)");
  res.min_rim_angle_deg = res.min_triangle_angle_near_rims_deg = nr > 0 ? 180.0 : 0.0;
  std::vector<int32_t> labels;
  for (int32_t a = 0; a < nr; ++a) {
    res.min_rim_angle_deg = std::min(res.min_rim_angle_deg, pass.cap_angle[a]);
    res.min_triangle_angle_near_rims_deg =
        std::min(res.min_triangle_angle_near_rims_deg, pass.wall_angle[a]);
    labels.push_back(-1 - a);
  }
  // Caps the input already has (labels ≥ 2, e.g. a surface capped by an earlier run) stay
  // outlets: they are ordered and numbered together with the new caps.
  for (int32_t l : existing_cap_labels(closed)) labels.push_back(l);
  res.outlets = order_and_label(mesh, labels, inlet);
  res.outlet_cut.assign(res.outlets.size(), -1);
  res.outlet_shift.assign(res.outlets.size(), 0.0);
  std::vector<int32_t> index;
  for (int32_t k = 0; k < nc; ++k)
    if (active[k]) index.push_back(k);
  for (const auto& [a, input] : pass.held_to_input) {
    const int32_t k = index[pass.cut.accepted[a]];
    res.held_to_input.push_back(
        "cut " + std::to_string(k) + " at " + format_point(cuts[k].point) +
        " made although a wall triangle at its rim has an angle of " + fmt_deg(pass.wall_angle[a]) +
        " deg (< " + fmt_deg(p.min_wall_angle_deg) + "): the input's own wall next to it has " +
        fmt_deg(input) + " deg");
  }
  for (int32_t a = 0; a < nr; ++a) {
    const int32_t id = mesh.face_labels[pass.cap_first[a]];
    const int32_t k = index[pass.cut.accepted[a]];
    res.outlet_cut[id - 2] = k;
    res.outlet_shift[id - 2] = shift[k];
    if (tries[k] > 0) ++res.retried;
  }
  res.mesh = std::move(mesh);
  res.seconds_checks += clock.seconds();
  std::ostringstream os;
  os << res.outlets.size() << " outlets, " << res.rejected.size() << " cuts left out";
  if (res.retried > 0) os << ", " << res.retried << " made on a later try";
  if (nr > 0) os << ", min cap angle " << fmt_deg(res.min_rim_angle_deg) << "°";
  stage.finish(os.str());
  return res;
}

}  // namespace arbor
