// OSMesa renderer of the arm with fixed-function OpenGL. llvmpipe allocates in every draw call (and an
// indexed draw more than a plain one: 12 against 8 blocks per frame, measured), so a frame is a single
// glDrawArrays: the visuals' unit meshes are posed on the CPU (~2500 distinct vertices, a few us), then
// spread into one client-side triangle list in GL eye coordinates, which GL lights (GL_LIGHT0,
// Lambertian) and rasterises into our own RGBA colour buffer.
#include "maif/plant/camera.hpp"

#include <GL/osmesa.h>

#include <GL/gl.h>

#include <algorithm>
#include <array>
#include <cmath>
#include <cstdlib>
#include <stdexcept>
#include <string>

#include "unit_meshes.hpp"

namespace maif::plant {
namespace {

using camera_detail::UnitMesh;

void require(bool condition, const std::string& reason) {
  if (!condition) throw std::invalid_argument("camera: " + reason);
}

// A visual of the URDF, ready to draw: which unit mesh, how it is scaled and posed in its link frame,
// and where its vertices go in the frame's vertex array.
struct DrawnShape {
  std::size_t link = 0;
  const UnitMesh* mesh = nullptr;
  Eigen::Matrix4d unit_shape_in_link = Eigen::Matrix4d::Identity();
  std::size_t first_vertex = 0;
};

Eigen::Vector3d unit_scale(std::size_t link, const Shape& shape) {
  Eigen::Vector3d scale = Eigen::Vector3d::Zero();
  switch (shape.kind) {
    case Shape::Kind::cylinder: scale = {shape.radius, shape.radius, shape.length}; break;
    case Shape::Kind::sphere: scale = Eigen::Vector3d::Constant(shape.radius); break;
    case Shape::Kind::box: scale = shape.size; break;
  }
  require(scale.allFinite() && (scale.array() > 0.0).all(),
          "visual of link " + std::to_string(link) + " has a non-positive or non-finite size");
  require(std::isfinite(shape.luminance) && shape.luminance >= 0.0 && shape.luminance <= 1.0,
          "visual of link " + std::to_string(link) + " has a luminance outside [0, 1]");
  return scale;
}

// Mesa 22's OSMesa dereferences a null screen (SIGSEGV) when GALLIUM_DRIVER names a driver it lacks,
// instead of returning no context; refuse such a setting before calling it.
void check_gallium_driver_variable() {
  const char* driver = std::getenv("GALLIUM_DRIVER");
  if (driver == nullptr || *driver == '\0') return;
  const std::string name = driver;
  if (name == "llvmpipe" || name == "softpipe" || name == "swr" || name == "zink") return;
  throw std::runtime_error("camera: OSMesa cannot create a GL context: GALLIUM_DRIVER='" + name +
                           "' names no software rasteriser (use llvmpipe or softpipe, or unset it)");
}

}  // namespace

struct Camera::Impl {
  CameraConfig config;
  PinholeView view;
  std::size_t link_count = 0;
  std::array<UnitMesh, 3> meshes;          // cylinder, sphere, box
  std::vector<DrawnShape> shapes;
  std::vector<GLfloat> posed;              // per distinct vertex: eye-space position (3), unit normal (3)
  std::vector<std::uint32_t> triangles;    // three indices into `posed` per triangle
  std::vector<GLfloat> vertices;           // the triangle list GL draws: `posed` spread by `triangles`
  std::vector<GLfloat> colours;            // per triangle-list vertex: the visual's grey level as RGB
  std::vector<std::uint8_t> rgba;          // OSMesa's colour buffer (s W x s H), rows from the bottom
  OSMesaContext context = nullptr;

  explicit Impl(const CameraConfig& c) : config(c), view(c.placement) {}

  int samples() const { return config.supersampling; }
  int buffer_width() const { return samples() * view.width(); }
  int buffer_height() const { return samples() * view.height(); }

  // Grey level of image pixel (row from the top, col): the rounded mean of its s x s samples' red
  // channel (R = G = B). Integer arithmetic: the same bytes on every machine that rasterises the same.
  std::uint8_t pixel(std::size_t row, std::size_t col) const {
    const std::size_t s = static_cast<std::size_t>(samples()), bw = static_cast<std::size_t>(buffer_width());
    const std::size_t bh = static_cast<std::size_t>(buffer_height());
    if (s == 1) return rgba[4 * (bw * (bh - 1 - row) + col)];
    unsigned sum = 0;
    for (std::size_t dy = 0; dy < s; ++dy) {
      const std::uint8_t* line = rgba.data() + 4 * (bw * (bh - 1 - (s * row + dy)) + s * col);  // GL rows start at the bottom
      for (std::size_t dx = 0; dx < s; ++dx) sum += line[4 * dx];
    }
    const unsigned n = static_cast<unsigned>(s * s);
    return static_cast<std::uint8_t>((sum + n / 2) / n);
  }

  const UnitMesh& mesh_of(Shape::Kind kind) const {
    switch (kind) {
      case Shape::Kind::cylinder: return meshes[0];
      case Shape::Kind::sphere: return meshes[1];
      case Shape::Kind::box: break;
    }
    return meshes[2];
  }

  void make_current() {
    if (OSMesaGetCurrentContext() == context) return;
    if (!OSMesaMakeCurrent(context, rgba.data(), GL_UNSIGNED_BYTE, buffer_width(), buffer_height()))
      throw std::runtime_error("camera: OSMesaMakeCurrent failed for a " + std::to_string(buffer_width()) + "x" +
                               std::to_string(buffer_height()) + " RGBA buffer");
  }

  // Unit meshes -> eye coordinates. Normals go through the inverse transpose of the linear part (the
  // shapes are scaled non-uniformly) and are renormalised.
  void pose_vertices(const std::vector<Eigen::Isometry3d>& link_poses) {
    for (const DrawnShape& shape : shapes) {
      const Eigen::Matrix4d eye_from_unit = view.gl_view() * link_poses[shape.link].matrix() * shape.unit_shape_in_link;
      const Eigen::Matrix3f linear = eye_from_unit.topLeftCorner<3, 3>().cast<float>();
      const Eigen::Vector3f translation = eye_from_unit.topRightCorner<3, 1>().cast<float>();
      const Eigen::Matrix3f normal_map = eye_from_unit.topLeftCorner<3, 3>().inverse().transpose().cast<float>();
      GLfloat* out = posed.data() + 6 * shape.first_vertex;
      const std::size_t count = shape.mesh->positions.size();
      for (std::size_t v = 0; v < count; ++v, out += 6) {
        const Eigen::Vector3f p = linear * shape.mesh->positions[v] + translation;
        const Eigen::Vector3f n = (normal_map * shape.mesh->normals[v]).normalized();
        out[0] = p.x(), out[1] = p.y(), out[2] = p.z(), out[3] = n.x(), out[4] = n.y(), out[5] = n.z();
      }
    }
    GLfloat* spread = vertices.data();
    for (const std::uint32_t index : triangles) {
      std::copy_n(posed.data() + 6 * index, 6, spread);
      spread += 6;
    }
  }
};

Camera::Camera(const ArmDescription& arm, const CameraConfig& config) : impl_(std::make_unique<Impl>(config)) {
  Impl& m = *impl_;
  require(config.background >= 0.0 && config.background <= 1.0, "background must lie in [0, 1]");
  require(config.ambient >= 0.0 && config.diffuse >= 0.0 && config.ambient + config.diffuse <= 1.0,
          "ambient and diffuse must be >= 0 with ambient + diffuse <= 1");
  require(config.light_towards.allFinite() && config.light_towards.norm() > 1e-9, "light direction must be non-zero");
  require(config.cylinder_segments >= 3 && config.sphere_stacks >= 2,
          "tessellation needs >= 3 cylinder segments and >= 2 sphere stacks");
  require(config.supersampling >= 1 && config.supersampling <= 8,
          "supersampling must be 1..8 samples per pixel side, got " + std::to_string(config.supersampling));
  require(static_cast<long>(config.supersampling) * config.placement.width <= 8192 &&
              static_cast<long>(config.supersampling) * config.placement.height <= 8192,
          "the rendered buffer (supersampling x size) must be at most 8192 px a side");
  m.meshes = {camera_detail::unit_cylinder(config.cylinder_segments), camera_detail::unit_sphere(config.sphere_stacks),
              camera_detail::unit_box()};
  m.link_count = arm.links.size();
  std::size_t vertex_count = 0;
  for (std::size_t i = 0; i < arm.links.size(); ++i) {
    for (const Shape& visual : arm.links[i].visuals) {
      DrawnShape shape;
      shape.link = i;
      shape.mesh = &m.mesh_of(visual.kind);
      const Eigen::Vector3d scale = unit_scale(i, visual);
      shape.unit_shape_in_link = visual.origin.matrix() * Eigen::Vector4d(scale.x(), scale.y(), scale.z(), 1.0).asDiagonal();
      shape.first_vertex = vertex_count;
      for (const std::uint32_t index : shape.mesh->triangles)
        m.triangles.push_back(static_cast<std::uint32_t>(vertex_count + index));
      vertex_count += shape.mesh->positions.size();
      m.colours.insert(m.colours.end(), 3 * shape.mesh->triangles.size(), static_cast<GLfloat>(visual.luminance));
      m.shapes.push_back(shape);
    }
  }
  m.posed.assign(6 * vertex_count, 0.0f);
  m.vertices.assign(6 * m.triangles.size(), 0.0f);
  m.rgba.assign(4 * static_cast<std::size_t>(m.buffer_width()) * static_cast<std::size_t>(m.buffer_height()), 0);

  check_gallium_driver_variable();
  m.context = OSMesaCreateContextExt(OSMESA_RGBA, 24, 0, 0, nullptr);
  if (m.context == nullptr)
    throw std::runtime_error(
        "camera: OSMesa could not create an off-screen GL context (libOSMesa found no software rasteriser: "
        "check Mesa's llvmpipe/softpipe and the GALLIUM_DRIVER variable)");
  try {
    m.make_current();
  } catch (...) {
    OSMesaDestroyContext(m.context);
    throw;
  }

  glViewport(0, 0, m.buffer_width(), m.buffer_height());
  glMatrixMode(GL_PROJECTION);
  glLoadMatrixd(m.view.gl_projection().data());
  glMatrixMode(GL_MODELVIEW);
  // The light direction is given in world coordinates; GL stores it transformed by the current modelview.
  glLoadMatrixd(m.view.gl_view().data());
  const Eigen::Vector3f towards = config.light_towards.normalized().cast<float>();
  const std::array<GLfloat, 4> light_position{towards.x(), towards.y(), towards.z(), 0.0f};
  const GLfloat a = static_cast<GLfloat>(config.ambient), d = static_cast<GLfloat>(config.diffuse);
  const std::array<GLfloat, 4> ambient{a, a, a, 1.0f}, diffuse{d, d, d, 1.0f}, none{0.0f, 0.0f, 0.0f, 1.0f};
  glLightfv(GL_LIGHT0, GL_POSITION, light_position.data());
  glLightfv(GL_LIGHT0, GL_AMBIENT, ambient.data());
  glLightfv(GL_LIGHT0, GL_DIFFUSE, diffuse.data());
  glLightfv(GL_LIGHT0, GL_SPECULAR, none.data());
  glLightModelfv(GL_LIGHT_MODEL_AMBIENT, none.data());
  glLoadIdentity();  // the vertices arrive in eye coordinates
  glEnable(GL_LIGHTING);
  glEnable(GL_LIGHT0);
  glColorMaterial(GL_FRONT, GL_AMBIENT_AND_DIFFUSE);
  glEnable(GL_COLOR_MATERIAL);
  glShadeModel(GL_SMOOTH);
  glEnable(GL_DEPTH_TEST);
  glDepthFunc(GL_LESS);
  glEnable(GL_CULL_FACE);
  glCullFace(GL_BACK);
  glDisable(GL_DITHER);  // exact grey levels, same bytes every run
  const GLfloat bg = static_cast<GLfloat>(config.background);
  glClearColor(bg, bg, bg, 1.0f);
  glClearDepth(1.0);
  glEnableClientState(GL_VERTEX_ARRAY);
  glEnableClientState(GL_NORMAL_ARRAY);
  glEnableClientState(GL_COLOR_ARRAY);
  glVertexPointer(3, GL_FLOAT, 6 * sizeof(GLfloat), m.vertices.data());
  glNormalPointer(GL_FLOAT, 6 * sizeof(GLfloat), m.vertices.data() + 3);
  glColorPointer(3, GL_FLOAT, 0, m.colours.data());
  if (const GLenum error = glGetError(); error != GL_NO_ERROR) {
    OSMesaMakeCurrent(nullptr, nullptr, 0, 0, 0);
    OSMesaDestroyContext(m.context);
    throw std::runtime_error("camera: OpenGL setup failed (glGetError = " + std::to_string(error) + ")");
  }
}

Camera::~Camera() {
  if (OSMesaGetCurrentContext() == impl_->context) OSMesaMakeCurrent(nullptr, nullptr, 0, 0, 0);
  OSMesaDestroyContext(impl_->context);
}

int Camera::width() const { return impl_->view.width(); }
int Camera::height() const { return impl_->view.height(); }
std::size_t Camera::pixel_count() const {
  return static_cast<std::size_t>(width()) * static_cast<std::size_t>(height());
}
const CameraConfig& Camera::config() const { return impl_->config; }
const PinholeView& Camera::view() const { return impl_->view; }

void Camera::check_read_size(std::size_t size) const {
  if (size != pixel_count())  // no message built on the good path: read() must not allocate
    throw std::invalid_argument("camera: read needs a buffer of " + std::to_string(pixel_count()) + " pixels, got " +
                                std::to_string(size));
}

void Camera::render(const std::vector<Eigen::Isometry3d>& link_poses) {
  Impl& m = *impl_;
  if (link_poses.size() != m.link_count)
    throw std::invalid_argument("camera: render needs " + std::to_string(m.link_count) + " link poses, got " +
                                std::to_string(link_poses.size()));
  for (std::size_t i = 0; i < link_poses.size(); ++i)
    if (!link_poses[i].matrix().allFinite())
      throw std::invalid_argument("camera: the pose of link " + std::to_string(i) + " is not finite");
  m.pose_vertices(link_poses);
  m.make_current();
  glClear(GL_COLOR_BUFFER_BIT | GL_DEPTH_BUFFER_BIT);
  glDrawArrays(GL_TRIANGLES, 0, static_cast<GLsizei>(m.triangles.size()));
  glFinish();  // OSMesa's colour buffer (m.rgba) holds the frame after this
}

void Camera::read(std::span<std::uint8_t> out) const {
  check_read_size(out.size());
  const std::size_t w = static_cast<std::size_t>(width()), h = static_cast<std::size_t>(height());
  for (std::size_t row = 0; row < h; ++row)
    for (std::size_t col = 0; col < w; ++col) out[w * row + col] = impl_->pixel(row, col);
}

void Camera::read(std::span<float> out) const {
  check_read_size(out.size());
  const std::size_t w = static_cast<std::size_t>(width()), h = static_cast<std::size_t>(height());
  for (std::size_t row = 0; row < h; ++row)
    for (std::size_t col = 0; col < w; ++col) out[w * row + col] = static_cast<float>(impl_->pixel(row, col)) / 255.0f;
}

}  // namespace maif::plant
