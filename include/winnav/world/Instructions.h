#pragma once
/// Natural-language instructions for procedural houses, worded the way R2R and REVERIE
/// annotators word theirs. describePath() turns a path through a House into step-by-step
/// R2R-style instructions ("Leave the bedroom through the door on your left, follow the
/// hallway past the table and wait by the fridge."); describeRemoteObject() gives a REVERIE-style
/// high-level command ("Go to the bathroom on level 2 and clean the sink").
///
/// Everything named comes from the path: rooms are rooms of path steps, objects are objects
/// standing in those rooms, and each Instruction lists exactly what its text names.
#include <cstdint>
#include <string>
#include <vector>

#include "winnav/core/Rng.h"
#include "winnav/world/House.h"

namespace winnav::world {

/// One node of a path as the generator sees it: position in the house frame (metres, z up;
/// z is the viewpoint height, so a floor change shows as a z jump of about floorHeightM)
/// and the House room id the node stands in.
struct PathStep {
  double x = 0, y = 0, z = 0;
  int32_t room = -1;
};

/// One generated instruction. mentionedRooms / mentionedObjects hold, without repeats and in
/// order of first mention, the House room ids and Object::objId values the text names.
struct Instruction {
  std::string text;
  std::vector<int32_t> mentionedRooms;
  std::vector<int64_t> mentionedObjects;
};

/// `count` R2R-style instructions (15–60 words each, pairwise different) for `path`, which
/// starts with the agent facing startHeadingRad (Matterport3D convention: radians from +y
/// towards +x, turning right is positive). Turns come from the geometry (initial turn relative
/// to the start heading, then the heading change between straight stretches of the path);
/// a z change above 1.5 m between steps is a stair climb or descent; landmarks are objects in
/// path rooms within 1.5 m of the path. Deterministic in rng.
/// Throws winnav::Error when the path has fewer than 2 steps, a step's room id is not a room
/// of the house, a coordinate is not finite, or count < 0.
std::vector<Instruction> describePath(const House& house, const std::vector<PathStep>& path,
                                      double startHeadingRad, int32_t count, Rng& rng);

/// Consecutive steps in two rooms of the same type on one floor read as one room, as a person
/// giving directions would say it (two hallway rooms in a row are one hallway).
std::vector<PathStep> joinSameTypeRooms(const House& house, std::vector<PathStep> steps);

/// A REVERIE-style high-level instruction naming the goal's room (by type name, plus its floor
/// when the house has several: "on level 2", "on the second floor", "upstairs") and the goal
/// object with a task verb that fits it ("clean the sink", "bring me the pillow", "turn off the
/// lamp", "water the plant"). May also name one other object of the same room near the goal
/// ("the lamp next to the bed"). Deterministic in rng.
/// Throws winnav::Error when goal.room is not a room of the house.
Instruction describeRemoteObject(const House& house, const Object& goal, Rng& rng);

/// The English noun the generators use for `object`: its raw name with '#' and '_' read as
/// spaces, lower case ("coffee#table" → "coffee table"), or its mpcat40 category when the name
/// is empty. Words naming a room type other than the object's own room are dropped
/// ("bathroom#cabinet" in a bedroom → "cabinet") so that no other room is named by accident.
/// Throws winnav::Error when object.room is not a room of the house.
std::string objectNoun(const House& house, const Object& object);

}  // namespace winnav::world
