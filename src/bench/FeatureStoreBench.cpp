#include "winnav/bench/FeatureStoreBench.h"

#include <vector>

#include "winnav/core/Error.h"
#include "winnav/core/Rng.h"
#include "winnav/core/Timer.h"
#include "winnav/features/FeatureStore.h"

namespace winnav::bench {

FeatureStoreBenchResult runFeatureStoreBench(const std::filesystem::path& file) {
  const auto store = features::loadStore(file);
  const auto keys = store->keys();
  WINNAV_CHECK(!keys.empty(), file.string(), ": no keys");
  Rng rng(1);
  std::vector<size_t> order(200000);
  for (auto& i : order) i = static_cast<size_t>(rng.uniformInt(0, static_cast<int64_t>(keys.size()) - 1));
  FeatureStoreBenchResult r;
  r.keys = keys.size();
  const Timer timer;
  for (const size_t i : order) r.checksum += store->features(keys[i])[0];
  r.lookupNs = 1e9 * timer.seconds() / static_cast<double>(order.size());
  return r;
}

}  // namespace winnav::bench
