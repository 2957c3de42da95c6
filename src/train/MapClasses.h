#pragma once
// Internal to winnav_train: the class indices every locality-map tensor uses — the 30 room
// types, then "none" (wall or outside the house) — and the target no loss reads.
#include <cstdint>

#include "winnav/core/RoomTypes.h"

namespace winnav::train::detail {

constexpr int64_t kNoneClass = kNumRoomTypes;  // class 30
constexpr int64_t kMapClasses = kNumRoomTypes + 1;
constexpr int64_t kIgnore = -100;

}  // namespace winnav::train::detail
