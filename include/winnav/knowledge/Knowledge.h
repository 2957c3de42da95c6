#pragma once
/// Locality Knowledge of houses (paper III-C): one summary viewpoint per room with the room's
/// type, and how rooms relate — joined by a doorway or navigable edge ("connected"), mutually
/// navigable with line of sight between their summary viewpoints ("navigable"), or
/// neighbouring but occluded ("visible" is false) — with the geodesic distance and relative
/// orientation between them. Built from labels (region instances of a labelled graph) or from
/// images (ORB matching of rendered panoramas, room types from the CNN room classifier).
#include <array>
#include <cstdint>
#include <filesystem>
#include <string>
#include <vector>

#include "winnav/io/JsonReader.h"

namespace winnav::knowledge {

struct KnowledgeRoom {
  int32_t id = 0;                ///< index in SceneKnowledge::rooms
  std::string summaryViewpoint;  ///< viewpoint id that represents the room
  std::string type;              ///< Matterport3D region code ("b", "k", ...)
  double x = 0, y = 0, z = 0;    ///< summary viewpoint position (labels: room centre), metres
  int32_t regionIndex = -1;      ///< labelled builds: the region instance; images: −1
};

struct KnowledgeRelation {
  int32_t a = 0, b = 0;      ///< room ids, a < b
  bool connected = false;    ///< a navigable edge (a doorway) joins the two rooms
  bool navigable = false;    ///< reachable from each other with line of sight (far matches)
  bool visible = false;      ///< some viewpoint of one sees some viewpoint of the other
  double geodesicM = 0;      ///< shortest-path distance between the summary viewpoints
  double bearingRad = 0;     ///< heading from a's summary viewpoint towards b's, world frame
};

struct SceneKnowledge {
  std::string scan;
  std::vector<KnowledgeRoom> rooms;
  std::vector<KnowledgeRelation> relations;  ///< sorted by (a, b), only related pairs
};

/// The knowledge of a dataset root: its source ("labels" or "images"), the thresholds it was
/// built with (JSON, recorded for reproducibility), and one SceneKnowledge per scan.
struct KnowledgeSet {
  std::string source;
  io::Json parameters = io::Json::object();
  std::vector<SceneKnowledge> scans;
};

/// `<dir>/knowledge.json`. Reading validates (room ids, relation ends, finite numbers) and
/// throws Error naming the file and field.
void writeKnowledge(const KnowledgeSet& set, const std::filesystem::path& dir);
KnowledgeSet readKnowledge(const std::filesystem::path& dir);

}  // namespace winnav::knowledge
