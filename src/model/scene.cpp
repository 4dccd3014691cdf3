// Scene: triangle meshes in one Embree 3 scene; batched ray casts and closest-point queries.
#include "contactfuse/model/scene.hpp"

#include <cmath>
#include <filesystem>
#include <fstream>
#include <limits>
#include <mutex>

#include <embree3/rtcore.h>

#include "blocking.hpp"

namespace contactfuse {
namespace {

constexpr kernels::Blocking kBlocking = kernels::kRayBlocking;
constexpr kernels::Blocking kPacketBlocking = kernels::kRayPacketBlocking;

/// Closest point to p on triangle (a, b, c), by the Voronoi regions of its vertices, edges and face.
/// Zero denominators (repeated vertices, common in exported meshes) fall back to a vertex, never NaN.
Eigen::Vector3d closest_on_triangle(const Eigen::Vector3d& p, const Eigen::Vector3d& a, const Eigen::Vector3d& b,
                                    const Eigen::Vector3d& c) {
  const Eigen::Vector3d ab = b - a, ac = c - a, ap = p - a;
  const double d1 = ab.dot(ap), d2 = ac.dot(ap);
  if (d1 <= 0 && d2 <= 0) return a;
  const Eigen::Vector3d bp = p - b;
  const double d3 = ab.dot(bp), d4 = ac.dot(bp);
  if (d3 >= 0 && d4 <= d3) return b;
  const double vc = d1 * d4 - d3 * d2;
  if (vc <= 0 && d1 >= 0 && d3 <= 0) return d1 - d3 > 0 ? Eigen::Vector3d(a + (d1 / (d1 - d3)) * ab) : a;
  const Eigen::Vector3d cp = p - c;
  const double d5 = ab.dot(cp), d6 = ac.dot(cp);
  if (d6 >= 0 && d5 <= d6) return c;
  const double vb = d5 * d2 - d1 * d6;
  if (vb <= 0 && d2 >= 0 && d6 <= 0) return d2 - d6 > 0 ? Eigen::Vector3d(a + (d2 / (d2 - d6)) * ac) : a;
  const double va = d3 * d6 - d5 * d4;
  if (va <= 0 && (d4 - d3) >= 0 && (d5 - d6) >= 0) {
    const double w = (d4 - d3) + (d5 - d6);
    return w > 0 ? Eigen::Vector3d(b + ((d4 - d3) / w) * (c - b)) : b;
  }
  if (!(va + vb + vc > 0)) return a;  // a degenerate (zero-area) triangle: its vertices are all there is
  const double denom = 1.0 / (va + vb + vc);
  return a + ab * (vb * denom) + ac * (vc * denom);
}

}  // namespace

struct Scene::Impl {
  RTCDevice device = nullptr;
  RTCScene scene = nullptr;
  bool committed = false;
  std::vector<std::string> names;
  std::optional<double> table_height_m;
  std::vector<std::vector<Eigen::Vector3d>> vertices;  // scene frame, for exact closest points
  std::vector<std::vector<Eigen::Vector3i>> triangles;
  std::mutex error_mutex;
  std::string error;  // set by Embree's error callback

  static void on_error(void* user, RTCError code, const char* message) {
    auto* self = static_cast<Impl*>(user);
    std::lock_guard<std::mutex> lock(self->error_mutex);
    if (self->error.empty())
      self->error = "Embree error " + std::to_string(static_cast<int>(code)) + ": " + (message ? message : "");
  }

  /// Throws the error Embree reported since the last check, naming what we were doing.
  void check(const std::string& doing) {
    std::lock_guard<std::mutex> lock(error_mutex);
    if (error.empty()) return;
    std::string message = doing + ": " + error;
    error.clear();
    throw SceneError(message);
  }

  ~Impl() {
    if (scene) rtcReleaseScene(scene);
    if (device) rtcReleaseDevice(device);
  }
};

TriangleMesh TriangleMesh::box(const Eigen::Vector3d& size) {
  TriangleMesh m;
  const Eigen::Vector3d h = size / 2;
  for (int i = 0; i < 8; ++i)
    m.vertices.emplace_back(i & 1 ? h.x() : -h.x(), i & 2 ? h.y() : -h.y(), i & 4 ? h.z() : -h.z());
  // Two triangles per face, counter-clockwise seen from outside.
  const int faces[6][4] = {{0, 2, 3, 1}, {4, 5, 7, 6}, {0, 1, 5, 4}, {2, 6, 7, 3}, {0, 4, 6, 2}, {1, 3, 7, 5}};
  for (const auto& f : faces) m.triangles.emplace_back(f[0], f[1], f[2]), m.triangles.emplace_back(f[0], f[2], f[3]);
  return m;
}

Scene::Scene() : impl_(std::make_unique<Impl>()) {
  impl_->device = rtcNewDevice(nullptr);
  if (!impl_->device)
    throw SceneError("cannot create an Embree device: " + std::to_string(static_cast<int>(rtcGetDeviceError(nullptr))));
  rtcSetDeviceErrorFunction(impl_->device, &Impl::on_error, impl_.get());
  impl_->scene = rtcNewScene(impl_->device);
  rtcSetSceneFlags(impl_->scene, RTC_SCENE_FLAG_ROBUST);  // no cracks between a box's triangles
  impl_->check("creating the scene");
}
Scene::~Scene() = default;
Scene::Scene(Scene&&) noexcept = default;
Scene& Scene::operator=(Scene&&) noexcept = default;

int Scene::add_mesh(const std::string& name, const TriangleMesh& mesh, const Eigen::Isometry3d& pose) {
  Impl& m = *impl_;
  if (mesh.triangles.empty()) throw SceneError("mesh '" + name + "' has no faces");
  for (std::size_t t = 0; t < mesh.triangles.size(); ++t)
    for (int k = 0; k < 3; ++k)
      if (mesh.triangles[t][k] < 0 || static_cast<std::size_t>(mesh.triangles[t][k]) >= mesh.vertices.size())
        throw SceneError("mesh '" + name + "': triangle " + std::to_string(t) + " uses vertex " +
                         std::to_string(mesh.triangles[t][k]) + " of " + std::to_string(mesh.vertices.size()));
  for (const Eigen::Vector3d& v : mesh.vertices)
    if (!v.allFinite()) throw SceneError("mesh '" + name + "' has a vertex that is NaN or infinite");
  std::vector<Eigen::Vector3d> placed;
  placed.reserve(mesh.vertices.size());
  for (const Eigen::Vector3d& v : mesh.vertices) placed.push_back(pose * v);

  RTCGeometry geometry = rtcNewGeometry(m.device, RTC_GEOMETRY_TYPE_TRIANGLE);
  auto* vb = static_cast<float*>(rtcSetNewGeometryBuffer(geometry, RTC_BUFFER_TYPE_VERTEX, 0, RTC_FORMAT_FLOAT3,
                                                         3 * sizeof(float), placed.size()));
  auto* ib = static_cast<unsigned*>(rtcSetNewGeometryBuffer(geometry, RTC_BUFFER_TYPE_INDEX, 0, RTC_FORMAT_UINT3,
                                                            3 * sizeof(unsigned), mesh.triangles.size()));
  if (!vb || !ib) {
    rtcReleaseGeometry(geometry);
    m.check("mesh '" + name + "'");
    throw SceneError("mesh '" + name + "': Embree could not allocate its buffers");
  }
  for (std::size_t i = 0; i < placed.size(); ++i)
    for (int k = 0; k < 3; ++k) vb[3 * i + static_cast<std::size_t>(k)] = static_cast<float>(placed[i][k]);
  for (std::size_t t = 0; t < mesh.triangles.size(); ++t)
    for (int k = 0; k < 3; ++k) ib[3 * t + static_cast<std::size_t>(k)] = static_cast<unsigned>(mesh.triangles[t][k]);
  rtcCommitGeometry(geometry);
  const unsigned id = rtcAttachGeometry(m.scene, geometry);
  rtcReleaseGeometry(geometry);
  m.check("mesh '" + name + "'");
  if (id != m.names.size()) throw SceneError("mesh '" + name + "': unexpected Embree geometry id");
  m.names.push_back(name);
  m.vertices.push_back(std::move(placed));
  m.triangles.push_back(mesh.triangles);
  m.committed = false;
  return static_cast<int>(id);
}

int Scene::add_table_plane(double height_m, double half_size_m) {
  TriangleMesh quad;
  quad.vertices = {{-half_size_m, -half_size_m, 0},
                   {half_size_m, -half_size_m, 0},
                   {half_size_m, half_size_m, 0},
                   {-half_size_m, half_size_m, 0}};
  quad.triangles = {{0, 1, 2}, {0, 2, 3}};
  Eigen::Isometry3d pose = Eigen::Isometry3d::Identity();
  pose.translate(Eigen::Vector3d(0, 0, height_m));
  const int index = add_mesh("table", quad, pose);
  impl_->table_height_m = std::max(impl_->table_height_m.value_or(height_m), height_m);
  return index;
}

std::optional<double> Scene::table_height_m() const { return impl_->table_height_m; }

void Scene::commit() {
  rtcCommitScene(impl_->scene);
  impl_->check("committing the scene");
  impl_->committed = true;
}

std::size_t Scene::geometry_count() const { return impl_->names.size(); }
const std::string& Scene::geometry_name(int index) const { return impl_->names.at(static_cast<std::size_t>(index)); }

void Scene::cast_rays(const RayBatch& rays, RayHits& out) const {
  if (!impl_->committed) throw SceneError("cast_rays before commit()");
  const std::size_t n = rays.size();
  // Embree takes rays in float and asserts that they are valid (Debian's build keeps its asserts):
  // every origin and direction component within ±1.844e18 (its FLT_LARGE; NaN fails too). A point or
  // joint value of a hostile log beyond that, or a zero direction, would abort the process. Refused
  // here, the whole batch, before any ray is cast.
  constexpr double kEmbreeLarge = 1.8e18;
  for (std::size_t i = 0; i < n; ++i) {
    const double v[6] = {rays.ox[i], rays.oy[i], rays.oz[i], rays.dx[i], rays.dy[i], rays.dz[i]};
    bool within = true;
    for (const double x : v) within = within && std::abs(x) <= kEmbreeLarge;
    if (!within || (v[3] == 0.0 && v[4] == 0.0 && v[5] == 0.0))
      throw SceneError("ray " + std::to_string(i) + " of " + std::to_string(n) +
                       (within ? " has a zero direction" : " has an origin or direction beyond ±1.8e18 m, or NaN"));
  }
  out.t.assign(n, std::numeric_limits<double>::infinity());
  out.geometry.assign(n, -1);
  RTCScene scene = impl_->scene;
  const float t_max =
      std::isfinite(rays.t_max) ? static_cast<float>(rays.t_max) : std::numeric_limits<float>::infinity();
  // Full packets of 16 consecutive rays (rtcIntersect16, flagged coherent: the callers' rays are a
  // camera's pixels in row order, or a camera's rays to the points of one view); the last n mod 16
  // rays, and batches under kPacketCutoff (the touch planner's three-ray probes, where a packet's
  // set-up costs more than it saves), one at a time. Packet p is always rays [16p, 16p + 16),
  // whatever the number of threads, and a ray's hit is the same either way (docs/benchmarks.md).
  constexpr std::size_t kLanes = 16, kPacketCutoff = 64;
  const std::size_t packets = n >= kPacketCutoff ? n / kLanes : 0;
  const auto single = [&](std::size_t i, RTCIntersectContext& context) {
    RTCRayHit rh{};
    rh.ray.org_x = static_cast<float>(rays.ox[i]), rh.ray.org_y = static_cast<float>(rays.oy[i]);
    rh.ray.org_z = static_cast<float>(rays.oz[i]);
    rh.ray.dir_x = static_cast<float>(rays.dx[i]), rh.ray.dir_y = static_cast<float>(rays.dy[i]);
    rh.ray.dir_z = static_cast<float>(rays.dz[i]);
    rh.ray.tnear = 0.0f;
    rh.ray.tfar = t_max;
    rh.ray.mask = ~0u;
    rh.hit.geomID = RTC_INVALID_GEOMETRY_ID;
    rtcIntersect1(scene, &context, &rh);
    if (rh.hit.geomID == RTC_INVALID_GEOMETRY_ID) return;
    out.t[i] = rh.ray.tfar;
    out.geometry[i] = static_cast<int>(rh.hit.geomID);
  };
  kernels::for_blocks(kPacketBlocking, packets, [&](std::size_t begin, std::size_t end) {
    RTCIntersectContext context;
    rtcInitIntersectContext(&context);
    context.flags = RTC_INTERSECT_CONTEXT_FLAG_COHERENT;
    alignas(64) RTCRayHit16 rh;
    alignas(64) const int valid[kLanes] = {-1, -1, -1, -1, -1, -1, -1, -1, -1, -1, -1, -1, -1, -1, -1, -1};
    for (std::size_t p = begin; p < end; ++p) {
      const std::size_t base = p * kLanes;
      for (std::size_t l = 0; l < kLanes; ++l) {
        const std::size_t i = base + l;
        rh.ray.org_x[l] = static_cast<float>(rays.ox[i]), rh.ray.org_y[l] = static_cast<float>(rays.oy[i]);
        rh.ray.org_z[l] = static_cast<float>(rays.oz[i]);
        rh.ray.dir_x[l] = static_cast<float>(rays.dx[i]), rh.ray.dir_y[l] = static_cast<float>(rays.dy[i]);
        rh.ray.dir_z[l] = static_cast<float>(rays.dz[i]);
        rh.ray.tnear[l] = 0.0f, rh.ray.tfar[l] = t_max, rh.ray.time[l] = 0.0f;
        rh.ray.mask[l] = ~0u, rh.ray.id[l] = static_cast<unsigned>(l), rh.ray.flags[l] = 0;
        rh.hit.geomID[l] = RTC_INVALID_GEOMETRY_ID, rh.hit.instID[0][l] = RTC_INVALID_GEOMETRY_ID;
      }
      rtcIntersect16(valid, scene, &context, &rh);
      for (std::size_t l = 0; l < kLanes; ++l) {
        if (rh.hit.geomID[l] == RTC_INVALID_GEOMETRY_ID) continue;
        out.t[base + l] = rh.ray.tfar[l];
        out.geometry[base + l] = static_cast<int>(rh.hit.geomID[l]);
      }
    }
  });
  RTCIntersectContext context;
  rtcInitIntersectContext(&context);
  for (std::size_t i = packets * kLanes; i < n; ++i) single(i, context);  // the tail: < 16 rays, or < 64 in all
}

void Scene::closest_points(std::span<const double> x, std::span<const double> y, std::span<const double> z,
                           double max_distance_m, ClosestPoints& out) const {
  if (!impl_->committed) throw SceneError("closest_points before commit()");
  const std::size_t n = x.size();
  constexpr double nan = std::numeric_limits<double>::quiet_NaN(), inf = std::numeric_limits<double>::infinity();
  out.x.assign(n, nan), out.y.assign(n, nan), out.z.assign(n, nan);
  out.distance.assign(n, inf);
  out.geometry.assign(n, -1);
  const Impl* impl = impl_.get();
  struct QueryState {
    const Impl* scene;
    Eigen::Vector3d p, best;
    double best_distance;
    int geometry;
  };
  // Embree finds the triangles whose bounds meet the query sphere; the exact distance is ours, in
  // double, and shrinks the sphere as better points turn up.
  const RTCPointQueryFunction visit = [](RTCPointQueryFunctionArguments* args) -> bool {
    auto* q = static_cast<QueryState*>(args->userPtr);
    const auto& v = q->scene->vertices[args->geomID];
    const Eigen::Vector3i& t = q->scene->triangles[args->geomID][args->primID];
    const Eigen::Vector3d c = closest_on_triangle(q->p, v[static_cast<std::size_t>(t[0])],
                                                  v[static_cast<std::size_t>(t[1])], v[static_cast<std::size_t>(t[2])]);
    const double d = (c - q->p).norm();
    if (!(d < q->best_distance)) return false;  // also refuses a NaN
    q->best_distance = d, q->best = c, q->geometry = static_cast<int>(args->geomID);
    args->query->radius = static_cast<float>(d);
    return true;
  };
  kernels::for_blocks(kBlocking, n, [&](std::size_t begin, std::size_t end) {
    RTCPointQueryContext context;
    for (std::size_t i = begin; i < end; ++i) {
      rtcInitPointQueryContext(&context);
      QueryState state{impl, {x[i], y[i], z[i]}, {}, max_distance_m, -1};
      RTCPointQuery query{};
      query.x = static_cast<float>(x[i]), query.y = static_cast<float>(y[i]), query.z = static_cast<float>(z[i]);
      // A point beyond ±1.8e18 m (or NaN) is near nothing (and Embree's asserts would abort on it).
      if (!(std::abs(x[i]) <= 1.8e18 && std::abs(y[i]) <= 1.8e18 && std::abs(z[i]) <= 1.8e18)) continue;
      query.time = 0.0f;
      query.radius = static_cast<float>(max_distance_m);
      rtcPointQuery(impl->scene, &query, &context, visit, &state);
      if (state.geometry < 0) continue;
      out.x[i] = state.best.x(), out.y[i] = state.best.y(), out.z[i] = state.best.z();
      out.distance[i] = state.best_distance;
      out.geometry[i] = state.geometry;
    }
  });
}

}  // namespace contactfuse
