#pragma once
/// Locality Knowledge from labelled navigation graphs (paper III-C, SPEC section 8): the
/// Matterport3D region labels (`regions/vp2room_label.json`) or a procedural world's, where
/// every viewpoint names its room instance. No images are used.
///
/// Rules (recorded in KnowledgeSet::parameters, key "rules"):
///  - room: a region instance (region_index ≥ 0) holding at least one `included` viewpoint;
///    viewpoints with region_index −1 or without a label are skipped. Rooms are numbered in
///    increasing region_index.
///  - summary viewpoint: the room's included viewpoint nearest (3-D Euclidean) to the centroid
///    of its included viewpoints, lowest graph node on ties; position = that viewpoint's pose.
///  - type: the rooms' region code (the most common label of its viewpoints, smallest code on
///    ties; in both data sets all viewpoints of a region carry the same code).
///  - connected: a navigable graph edge (`unobstructed`, both ends included) joins a viewpoint
///    of one room to a viewpoint of the other (a doorway or an open passage), and the edge does
///    not cross a third room: no viewpoint of another room on the same floor (|dz| <
///    kSameFloorDzM) lies within kThroughRadiusM of the edge's middle part (projection between
///    kThroughEndFraction and 1 − kThroughEndFraction of its length). Without that check a
///    quarter of the procedural "connections" are long edges through two doorways in line;
///    with it they equal the generator's door pairs (840 of 841 on the default world).
///  - visible: the `visible` flag holds between some viewpoint of one room and some of the other.
///  - navigable: "direct access with line of sight": some viewpoint u of one room and some v of
///    the other see each other (`visible`) and v is at most kNavigableMaxHops = 2 graph edges
///    from u. Connected pairs whose edge ends see each other are navigable; a bedroom seen
///    across a hallway two steps away is navigable; a room seen through a window but reached
///    only by a detour is visible, not navigable.
///  - geodesicM: graph shortest-path distance between the two summary viewpoints, metres;
///    −1 when they are in different connected components.
///  - bearingRad: heading from a's summary viewpoint towards b's, from +y towards +x, [0, 2π).
///  Relations are kept only for pairs with at least one flag, sorted by (a, b).
#include <cstdint>
#include <filesystem>
#include <string>
#include <vector>

#include "winnav/knowledge/Knowledge.h"

namespace winnav::knowledge {

/// Most graph edges between the two mutually visible viewpoints of a navigable pair.
constexpr int32_t kNavigableMaxHops = 2;
/// An edge passing this close (horizontally, metres) to a viewpoint of a third room crosses it.
constexpr double kThroughRadiusM = 1.0;
/// Ends of an edge (fraction of its length) where a third room's viewpoint does not count.
constexpr double kThroughEndFraction = 0.05;
/// Viewpoints closer than this in height are on the same floor, metres.
constexpr double kSameFloorDzM = 1.5;

/// Builds the knowledge of dataset `root` (connectivity/ and regions/vp2room_label.json) for
/// `scans` (all of scans.txt when empty), one scan per task on `threads` threads (<= 0:
/// default); the result is in the order of `scans` (or scans.txt) and does not depend on the
/// thread count. source = "labels". Throws Error when the root, a connectivity file or the
/// label file is missing or malformed, or a scan has no labels at all.
KnowledgeSet buildFromLabels(const std::filesystem::path& root,
                             const std::vector<std::string>& scans = {}, int32_t threads = 0);

}  // namespace winnav::knowledge
