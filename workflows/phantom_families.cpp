#include "workflows/phantom_families.h"

#include <vtkSmartPointer.h>
#include <vtkSmoothPolyDataFilter.h>

#include <iterator>

#include "core/components.h"
#include "core/errors.h"
#include "core/select.h"
#include "phantoms/phantom_fov.h"
#include "phantoms/phantom_label_noise.h"
#include "phantoms/phantom_open_ends.h"
#include "surface/decimate.h"
#include "surface/extract.h"
#include "surface/smooth.h"
#include "surface/vtk_convert.h"
#include "workflows/image_border.h"

namespace arbor {

PhantomFamily parse_phantom_family(const std::string& name) {
  if (name == "stubs") return PhantomFamily::stubs;
  if (name == "flared") return PhantomFamily::flared;
  if (name == "flared_open") return PhantomFamily::flared_open;
  if (name == "thin_ridged") return PhantomFamily::thin_ridged;
  if (name == "coarse") return PhantomFamily::coarse;
  if (name == "coarse_extreme") return PhantomFamily::coarse_extreme;
  throw InvalidInput(
      "phantom family: '" + name +
      "' is not one of stubs, flared, flared_open, thin_ridged, coarse, coarse_extreme");
}

std::string phantom_family_name(PhantomFamily f) {
  switch (f) {
    case PhantomFamily::stubs:
      return "stubs";
    case PhantomFamily::flared:
      return "flared";
    case PhantomFamily::flared_open:
      return "flared_open";
    case PhantomFamily::thin_ridged:
      return "thin_ridged";
    case PhantomFamily::coarse_extreme:
      return "coarse_extreme";
    default:
      return "coarse";
  }
}

PhantomParams family_params(PhantomFamily f, uint32_t seed) {
  switch (f) {
    case PhantomFamily::stubs:
      return stub_family(seed);
    case PhantomFamily::flared:
    case PhantomFamily::flared_open:
      return flared_family(seed);
    case PhantomFamily::thin_ridged:
      return thin_ridged_family(seed);
    case PhantomFamily::coarse_extreme: {
      PhantomParams p = coarse_family(seed);
      p.spacing = kCoarseExtremeSpacing;
      return p;
    }
    default:
      return coarse_family(seed);
  }
}

namespace {

// The component of `m` holding the vertex nearest `x`.
TriMesh keep_component_at(const TriMesh& m, const Vec3& x) {
  const Topology topo = build_topology(m);
  const Components c = connected_components(m, topo);
  if (c.count <= 1) return m;
  int32_t nearest = 0;
  for (int32_t v = 1; v < static_cast<int32_t>(m.points.size()); ++v)
    if ((m.points[v] - x).squaredNorm() < (m.points[nearest] - x).squaredNorm()) nearest = v;
  int32_t id = -1;
  for (size_t t = 0; t < m.triangles.size() && id < 0; ++t)
    for (int32_t v : m.triangles[t])
      if (v == nearest) id = c.face_component[t];
  std::vector<char> keep(m.triangles.size());
  for (size_t t = 0; t < keep.size(); ++t) keep[t] = c.face_component[t] == id;
  return select_triangles(m, keep);
}

}  // namespace

TriMesh family_surface(PhantomFamily f, const PhantomTree& tree, const PhantomParams& p,
                       std::vector<PhantomTip>* openings, const FamilySmoothing& smoothing,
                       const FamilyView& view) {
  if (openings) openings->clear();
  ImageGeometry g = phantom_geometry(tree, phantom_spacing(p));
  const bool flared = f == PhantomFamily::flared || f == PhantomFamily::flared_open;
  if (view.axis >= 0) {
    if (flared) throw InvalidInput("family_surface: a field of view is for the mask families");
    FieldOfView fov = crop_field_of_view(tree, g, view.axis, view.keep);
    g = fov.geometry;
    if (openings) *openings = std::move(fov.tips);
  }
  if (flared) {
    const TriMesh s = extract_isosurface(signed_distance_field(tree, g), 0.0);
    if (f == PhantomFamily::flared) return s;
    // A vertex snapped onto a cut plane can leave a rim touching itself (a bow-tie; the
    // flared tree of seed 5), a deeper cut a rim off its plane: then other depths.
    const double scales[] = {1.0, 0.75, 1.25, 0.5, 1.5};
    OpenEndsParams op;
    for (size_t i = 0;; ++i) {
      op.depth_scale = scales[i];
      try {
        if (openings) openings->clear();
        return open_flat_ends(s, tree, op, openings);
      } catch (const StageError&) {
        if (i + 1 == std::size(scales)) throw;  // the last depth tried
      }
    }
  }
  MaskImage mask = rasterize_mask(tree, g);
  SmoothParams sp;
  if (f == PhantomFamily::thin_ridged) {
    add_label_noise(mask, p.label_noise, p.seed);
    sp.iterations = 5;
  }
  // Islands of the label (the decimated families need one component: decimate_surface).
  if (p.label_islands > 0 && (f == PhantomFamily::stubs || f == PhantomFamily::thin_ridged))
    add_label_islands(mask, p.label_islands, p.seed);
  if (smoothing.iterations >= 0) {
    sp.iterations = smoothing.iterations, sp.method = smoothing.method;
    sp.passband = smoothing.passband;
    if (smoothing.vtk_laplacian) sp.method = SmoothingMethod::none;
  }
  ExtractParams ep;
  ep.largest_component = p.label_islands == 0;  // islands stay, as another tool keeps them
  // Through a field of view the root's piece may not be the largest (what the border cuts
  // off can come back into the image elsewhere): keep the piece the truth describes.
  const bool root_piece = view.axis >= 0 && ep.largest_component;
  if (root_piece) ep.largest_component = false;
  TriMesh s = extract_surface(mask, ep);
  if (root_piece) s = keep_component_at(s, tree.segments[0].axis.front());
  // The decimated families stand for models from other tools, whose faces on the border
  // are smoothed round: only the label families' surfaces are the surface stage's own.
  const bool decimated = f == PhantomFamily::coarse || f == PhantomFamily::coarse_extreme;
  const bool open = smoothing.open_image_border && !decimated;
  BorderFaces faces;
  OpenEndParams border;
  border.min_wall_angle_deg = smoothing.border_wall_angle_deg;
  if (open) faces = find_image_border_faces(s, mask, border);
  const std::vector<Vec3> before = open && smoothing.vtk_laplacian ? s.points : std::vector<Vec3>();
  smooth_surface(s, sp, open ? &faces.pinned : nullptr);
  if (smoothing.iterations > 0 && smoothing.vtk_laplacian) {
    auto lap = vtkSmartPointer<vtkSmoothPolyDataFilter>::New();
    lap->SetInputData(to_vtk(s));
    lap->SetNumberOfIterations(smoothing.iterations);
    lap->SetRelaxationFactor(0.1);
    lap->FeatureEdgeSmoothingOff();
    lap->BoundarySmoothingOff();
    lap->Update();
    s = from_vtk(lap->GetOutput(), "laplacian-smoothed phantom");
    if (open && s.points.size() == before.size())  // VTK's filter moves the pinned ones too
      for (size_t v = 0; v < before.size(); ++v)
        if (faces.pinned[v]) s.points[v] = before[v];
  }
  if (f == PhantomFamily::coarse) s = decimate_surface(s, kCoarseFamilyReduction);
  if (f == PhantomFamily::coarse_extreme) s = decimate_surface(s, kCoarseExtremeReduction);
  if (open) s = open_image_border(s, faces, border).mesh;
  return s;
}

std::vector<PhantomTip> family_truth(PhantomFamily f, const PhantomTree& tree,
                                     const std::vector<PhantomTip>& openings) {
  if (f != PhantomFamily::flared_open) return openings.empty() ? tree.tips : openings;
  std::vector<PhantomTip> truth = openings;
  for (const PhantomTip& t : tree.tips)
    if (!t.flat) truth.push_back(t);
  return truth;
}

}  // namespace arbor
