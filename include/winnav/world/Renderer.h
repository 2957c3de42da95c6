#pragma once
/// CPU RGB-D renderer for procedural houses (House.h): ray casting of walls with door openings,
/// floors, ceilings, stairs, furniture boxes and the outside, seen by the Matterport3D camera of
/// Camera.h (view index ix: heading (ix % 12)·30° from +y towards +x, elevation
/// (ix / 12 − 1)·30°, vertical field of view 60°).
///
/// Geometry as rendered:
///  - each room is the column rect × [floorZ, floorZ + ceilingHeightM]; its four walls are solid
///    at every height except inside a door opening (door segment, floorZ .. floorZ + heightM),
///    where a ray passes into the neighbouring room (or the outside for roomB = −1);
///  - floors and ceilings are solid planes, except over a Stairs rect: the lower stair room's
///    ceiling and the upper stair room's floor are open there (the stairwell). The flight is a
///    solid staircase of steps (about 0.18 m risers) rising from the lower floor to the upper
///    one across Stairs::rect along +x or +y;
///  - objects are boxes: footprint × [room floor + z0, room floor + z1]; a ray only meets the
///    objects of the room it is crossing;
///  - through an outside door a ray sees sky (depth 0) or the ground plane z = 0.
/// Surfaces carry deterministic procedural textures per Material (paint stucco, wood planks,
/// tile grid, carpet noise, stone blocks, fabric weave, ...) tinted by the room/object colours,
/// with skirting boards, door frames and darkened box edges. The textures are made so that
/// OpenCV ORB finds keypoints: a horizon view of a furnished room at 160×120 gives >= 100 with
///   cv::ORB::create(500, 1.2f, 8, /*edgeThreshold*/ 15, 0, 2, cv::ORB::HARRIS_SCORE,
///                   /*patchSize*/ 15, /*fastThreshold*/ 10)
/// (tests/world/test_renderer.cpp checks it).
///
/// Rendering is a pure function of (house, config size, pose): the same inputs give identical
/// bytes whatever the thread count. A Renderer is immutable after construction and may be used
/// from several threads at once.
#include <cstdint>
#include <filesystem>
#include <memory>
#include <vector>

#include "winnav/core/Fields.h"
#include "winnav/world/House.h"

namespace winnav::world {

/// Image size and threading of a Renderer.
struct RenderConfig {
  int32_t widthPx = 160;   ///< image width, pixels (the camera is meant to be 4:3)
  int32_t heightPx = 120;  ///< image height, pixels
  int32_t threads = 0;     ///< worker threads of renderPanorama; 0 = defaultThreadCount()
  template <typename Self, typename Visit>
  static void fields(Self& c, Visit&& visit) {
    visit(Field("widthPx", "image width, pixels").flag("--width").in(1, 4096), c.widthPx);
    visit(Field("heightPx", "image height, pixels").flag("--height").in(1, 4096), c.heightPx);
    visit(Field("threads", "rendering threads (0: default)").atLeast(0), c.threads);
  }
  /// Throws Error for a size outside 1..4096 pixels or a negative thread count.
  void validate() const;
};

/// One rendered view.
struct ViewImage {
  int32_t widthPx = 0;
  int32_t heightPx = 0;
  std::vector<uint8_t> rgb;   ///< [H, W, 3] row-major, RGB order
  std::vector<float> depthM;  ///< [H, W] distance along the optical axis, metres; 0 = nothing
                              ///< hit (sky)
};

/// Ray-casting renderer of one house. Construction precomputes per room its walls, door
/// openings, stairwell holes and boxes; rendering allocates nothing once `out` has its size.
class Renderer {
 public:
  /// Throws Error for a bad config (RenderConfig::validate) or a house whose doors do not lie
  /// on a wall of their rooms.
  Renderer(const House& house, const RenderConfig& config);

  /// Renders view `viewIndex` (0..35) of a camera at world position (x, y, z), metres (z is
  /// absolute, e.g. house.floorZ(f) + house.cameraHeightM). The camera's room is the room at
  /// (x, y) on floor floor(z / floorHeightM) (the upper stair room when z is above the lower
  /// one's ceiling inside the stairwell); outside every room it sees only sky and ground.
  /// `out` is resized to the config size (no allocation when it already has it).
  /// Throws Error for a view index outside 0..35 or a non-finite position.
  void renderView(double x, double y, double z, int32_t viewIndex, ViewImage& out) const;

  /// All 36 views at (x, y, z), index = view index; rendered in parallel over views on
  /// RenderConfig::threads threads (parallelFor).
  std::vector<ViewImage> renderPanorama(double x, double y, double z) const;
  /// As above into `views` (resized to 36), reusing its buffers: no allocation once sized.
  void renderPanorama(double x, double y, double z, std::vector<ViewImage>& views) const;

  const RenderConfig& config() const { return config_; }

  struct Scene;  ///< precomputed geometry (Renderer.cpp)

 private:
  RenderConfig config_;
  std::shared_ptr<const Scene> scene_;
};

/// Writes the view's colour image as an 8-bit RGB PNG. Throws Error naming the file on failure.
void writeViewPng(const ViewImage& view, const std::filesystem::path& pngFile);

/// Writes the view's depth as a 16-bit single-channel PNG in millimetres (clamped to 65535;
/// 0 = nothing hit). Throws Error naming the file on failure.
void writeDepthPng(const ViewImage& view, const std::filesystem::path& pngFile);

/// Writes a panorama of the 36 views of renderPanorama as one RGB PNG: three rows of 12 views
/// side by side (heading 0°..330° from left to right), elevation +30° on top (views 24..35),
/// the horizon in the middle (12..23), −30° at the bottom (0..11); with `horizonOnly` only the
/// middle row. Throws Error for a count other than 36, views of different sizes, or a write
/// failure (naming the file).
void writePanoramaStrip(const std::vector<ViewImage>& views36, const std::filesystem::path& pngFile,
                        bool horizonOnly = false);

}  // namespace winnav::world
