#include "winnav/experiments/ResultsFile.h"

#include <algorithm>
#include <fstream>
#include <map>
#include <set>
#include <sstream>
#include <tuple>

#include "winnav/core/AtomicFile.h"
#include "winnav/core/BoundedRead.h"
#include "winnav/core/Error.h"
#include "winnav/experiments/ResultsTable.h"
#include "winnav/experiments/Scores.h"
#include "winnav/train/LocalityTrainConfig.h"
#include "winnav/experiments/Table.h"
#include "winnav/viz/Curves.h"

namespace winnav::experiments {
namespace fs = std::filesystem;
using io::Json;

namespace {

const std::vector<std::string> kSplits = {"val_seen", "val_unseen"};
const std::vector<std::string>& rowMetrics(io::Task task) {
  static const std::vector<std::string> kR2R = {"sr", "spl", "ne", "ndtw"};
  return task == io::Task::kReverie ? resultMetrics(task) : kR2R;
}

Json statistics(const std::vector<double>& values) {
  const MeanStd s = sampleMeanStd(values);
  return Json{{"mean", s.mean}, {"std", s.std}, {"values", values}};
}

}  // namespace

std::vector<Json> jsonLines(const fs::path& file) {
  std::vector<Json> out;
  std::ifstream in(file);
  int64_t lineNo = 0;
  for (std::string line; getLineBounded(in, line, file.string(), lineNo + 1);) {
    ++lineNo;
    if (line.empty()) continue;
    out.push_back(io::parseJson(line, file.string() + ": line " + std::to_string(lineNo)));
  }
  return out;
}

RunRecord readRunRecord(const fs::path& run, const std::string& label, RunScores scores) {
  RunRecord r;
  r.dir = run;
  r.label = label;
  const fs::path configFile = run / "config.json";
  WINNAV_CHECK(fs::exists(configFile), configFile.string(), ": missing (not an agent run folder)");
  const Json config = io::readJsonFile(configFile);
  const io::JsonWhere where(configFile.string());
  const train::AgentTrainConfig c =
      train::AgentTrainConfig::fromJson(io::requireField(config, "train", where), configFile.string());
  const fs::path data = io::asString(io::requireField(config, "data", where), where.field("data"));
  r.world = fs::exists(data / "world.json") ? "procedural" : "mp3d";
  r.task = c.task;
  r.agent = models::agentKindName(c.agent);
  const bool local = models::usesLocality(c.agent);
  r.map = local ? enumName(c.map) : "none";
  if (local && fs::exists(c.locality / "config.json")) {
    const Json lc = io::readJsonFile(c.locality / "config.json");
    if (lc.contains("train") && lc["train"].contains("grid")) r.grid = lc["train"]["grid"].get<int32_t>();
  }
  r.seed = c.seed;
  const fs::path lastFile = run / "last.json";
  WINNAV_CHECK(fs::exists(lastFile), lastFile.string(), ": missing (the run never checkpointed)");
  const Json last = io::readJsonFile(lastFile);
  const io::JsonWhere lastWhere(lastFile.string());
  r.iterations = static_cast<int32_t>(io::asInt(io::requireField(last, "iteration", lastWhere), lastWhere.field("iteration")));

  int32_t processes = 1;
  const fs::path sessions = run / "sessions.jsonl";
  if (fs::exists(sessions)) {
    double seconds = 0;
    int64_t firstRecorded = -1;
    for (const Json& s : jsonLines(sessions)) {
      const io::JsonWhere at(sessions.string());
      seconds += io::asFiniteNumber(io::requireField(s, "seconds", at), at.field("seconds"));
      const int64_t first = io::asInt(io::requireField(s, "first_iteration", at), at.field("first_iteration"));
      if (firstRecorded < 0 || first < firstRecorded) firstRecorded = first;
      const auto p = static_cast<int32_t>(io::asInt(io::requireField(s, "processes", at), at.field("processes")));
      const auto t = static_cast<int32_t>(io::asInt(io::requireField(s, "threads", at), at.field("threads")));
      r.cores = std::max(r.cores, p * t);
      processes = std::max(processes, p);
    }
    // A session killed before it wrote its line (the session ended, not --max-minutes) leaves
    // its iterations out: their time is the "seconds" of the validation line where the next
    // session resumed (exact when the missing time is one session from iteration 1).
    if (firstRecorded > 1) {
      for (const Json& line : jsonLines(run / "log.jsonl")) {
        if (line.contains("val_unseen") && line.value("iteration", int64_t{-1}) == firstRecorded - 1) {
          seconds += line.value("seconds", 0.0);
        }
      }
    }
    r.minutes = seconds / 60;
  }
  const fs::path reportFile = run / "report.json";
  const io::JsonWhere at(reportFile.string());
  const Json report = fs::exists(reportFile) ? io::readJsonFile(reportFile) : Json();
  r.scores = scores;
  if (scores == RunScores::kBest && !report.is_null()) {
    r.valSeen = scoresFromJson(io::requireField(report, "val_seen", at), reportFile.string());
    r.valUnseen = scoresFromJson(io::requireField(report, "val_unseen", at), reportFile.string());
    r.scoresFrom = "report.json";
  } else {
    // A validation of log.jsonl: the best so far by the run's own rule (a run that has not
    // finished), the best by val_seen SPL, or the last.
    const fs::path log = run / "log.jsonl";
    const std::string rule = scores == RunScores::kBestValSeen ? "val_seen" : enumName(c.select);
    const io::JsonWhere logAt(log.string());
    auto spl = [&](const Json& line) { return io::requireField(line, rule, logAt).value("spl", -1.0); };
    const Json* chosen = nullptr;
    std::vector<Json> lines = jsonLines(log);
    for (const Json& line : lines) {
      if (!line.contains("val_unseen")) continue;
      if (chosen == nullptr || scores == RunScores::kLast || spl(line) > spl(*chosen)) chosen = &line;
    }
    WINNAV_CHECK(chosen != nullptr, log.string(), ": no validation yet (nothing to report)");
    r.valSeen = scoresFromJson((*chosen)["val_seen"], log.string());
    r.valUnseen = scoresFromJson((*chosen)["val_unseen"], log.string());
    r.scoresFrom = "log.jsonl@" + std::to_string((*chosen)["iteration"].get<int64_t>());
    if (scores == RunScores::kBestValSeen) r.scoresFrom += " (best val_seen SPL)";
    if (scores == RunScores::kLast) r.scoresFrom += " (last validation)";
  }
  if (!fs::exists(sessions) && !report.is_null()) {
    r.minutes = io::asFiniteNumber(io::requireField(report, "seconds", at), at.field("seconds")) / 60;
    r.cores = c.threads;
  }
  r.recipe = Json{{"il_weight", c.ilWeight},
                  {"rl_weight", c.rlWeight},
                  {"aug", c.aug.empty() ? "" : c.aug.filename().string()},
                  {"aug_ratio", c.aug.empty() ? 0.0 : c.augRatio},
                  {"lr", c.lr},
                  {"lr_schedule", enumName(c.lrSchedule)},
                  {"batch", c.batchSize * processes},
                  {"init", c.init.empty() ? "" : c.init.string()},
                  {"profile", enumName(c.profile)}};
  return r;
}

LocalityRecord readLocalityRecord(const fs::path& evalFile, const std::string& label) {
  LocalityRecord r;
  r.evalFile = evalFile;
  r.label = label;
  WINNAV_CHECK(fs::exists(evalFile), evalFile.string(), ": missing (write it with winnav locality eval --json)");
  const Json e = io::readJsonFile(evalFile);
  const io::JsonWhere where(evalFile.string());
  auto text = [&](const Json& j, const io::JsonWhere& at, const char* key) {
    return io::asString(io::requireField(j, key, at), at.field(key));
  };
  r.run = text(e, where, "run");
  const fs::path data = text(e, where, "data");
  r.world = fs::exists(data / "world.json") ? "procedural" : "mp3d";
  r.split = text(e, where, "split");
  r.labels = text(e, where, "labels");
  auto percent = [&](const char* method, const char* metric) {
    const io::JsonWhere at = where.field(method);
    const Json& m = io::requireField(e, method, where);
    return 100.0 * io::asFiniteNumber(io::requireField(m, metric, at), at.field(metric));
  };
  r.accuracy = percent("predictor", "accuracy");
  r.hiddenAccuracy = percent("predictor", "hidden_accuracy");
  r.miou = percent("predictor", "miou");
  r.priorMiou = percent("prior_only", "miou");
  r.visibleMiou = percent("visible_only", "miou");

  const fs::path configFile = r.run / "config.json";
  WINNAV_CHECK(fs::exists(configFile), configFile.string(), ": missing (", evalFile.string(),
               " names a run that is not a locality train folder)");
  const Json config = io::readJsonFile(configFile);
  const io::JsonWhere at(configFile.string());
  const train::LocalityTrainConfig c =
      train::LocalityTrainConfig::fromJson(io::requireField(config, "train", at), configFile.string());
  r.grid = c.grid;
  r.seed = c.seed;
  r.cores = c.threads;
  r.init = c.init;
  r.trainWorld = fs::exists(fs::path(text(config, at, "data")) / "world.json") ? "procedural" : "mp3d";
  for (const Json& line : jsonLines(r.run / "log.jsonl")) {
    if (!line.contains("epoch")) continue;
    ++r.epochs;
    r.minutes += line.value("seconds", 0.0) / 60;
  }
  WINNAV_CHECK(r.epochs > 0, (r.run / "log.jsonl").string(), ": no epoch yet (nothing to report)");
  return r;
}

Json localityResultsJson(const std::string& experiment, const std::string& caption,
                         const std::vector<LocalityRecord>& records) {
  using Key = std::tuple<std::string, std::string, int32_t, std::string, std::string>;
  std::vector<Key> order;
  std::map<Key, std::vector<const LocalityRecord*>> groups;
  for (const LocalityRecord& r : records) {
    const Key key{r.label, r.split, r.grid, r.world, r.labels};
    if (!groups.count(key)) order.push_back(key);
    groups[key].push_back(&r);
  }
  Json rows = Json::array();
  for (const Key& key : order) {
    const auto& group = groups[key];
    const LocalityRecord& first = *group.front();
    Json row{{"label", first.label}, {"world", first.world},   {"task", "locality"},
             {"split", first.split}, {"grid", first.grid},     {"labels", first.labels},
             {"train_world", first.trainWorld}, {"epochs", first.epochs},
             {"init", first.init.empty() ? "" : first.init.string()}};
    Json seeds = Json::array(), dirs = Json::array(), from = Json::array();
    std::map<std::string, std::vector<double>> values;
    double minutes = 0;
    int32_t cores = 0;
    for (const LocalityRecord* r : group) {
      seeds.push_back(r->seed);
      dirs.push_back(fs::absolute(r->run).lexically_normal().string());
      from.push_back(fs::absolute(r->evalFile).lexically_normal().string());
      values["accuracy"].push_back(r->accuracy);
      values["hidden_accuracy"].push_back(r->hiddenAccuracy);
      values["miou"].push_back(r->miou);
      values["prior_miou"].push_back(r->priorMiou);
      values["visible_miou"].push_back(r->visibleMiou);
      minutes += r->minutes;
      cores = std::max(cores, r->cores);
    }
    row["seeds"] = seeds;
    for (const auto& [metric, v] : values) row[metric] = statistics(v);
    row["minutes"] = minutes / static_cast<double>(group.size());
    row["cores"] = cores;
    row["runs"] = dirs;
    row["scores_from"] = from;
    rows.push_back(std::move(row));
  }
  return Json{{"experiment", experiment}, {"caption", caption}, {"rows", rows}};
}

RunRecord rescoredRunRecord(RunRecord record, const fs::path& valSeenEval, const fs::path& valUnseenEval,
                            const std::string& map) {
  auto read = [&](const fs::path& file, const char* split) {
    train::AgentScores s = scoresFromJson(io::readJsonFile(file), file.string());
    WINNAV_CHECK(s.split == split, file.string(), ": field 'split' is '", s.split, "', but it stands for ", split);
    WINNAV_CHECK(s.task == record.task, file.string(), ": field 'task' is '", io::taskName(s.task), "', but ",
                 record.dir.string(), " was trained on ", io::taskName(record.task));
    return s;
  };
  record.valSeen = read(valSeenEval, "val_seen");
  record.valUnseen = read(valUnseenEval, "val_unseen");
  record.scoresFrom = valSeenEval.string() + "," + valUnseenEval.string();
  if (!map.empty()) {
    WINNAV_CHECK(record.map != "none", "results collect: --rescored map '", map, "' for ", record.dir.string(),
                 ", a ", record.agent, " run, which reads no locality map");
    record.map = enumName(train::parseMapSource(map));
  }
  return record;
}

Json keepPreviousRows(const Json& previous, const std::string& previousFile, Json fresh) {
  const Json* rows = previous.is_object() && previous.contains("rows") ? &previous.at("rows") : nullptr;
  WINNAV_CHECK(rows && rows->is_array(), previousFile, ": field 'rows' is missing or not an array");
  WINNAV_CHECK(previous.value("experiment", std::string()) == fresh.value("experiment", std::string()), previousFile,
               ": field 'experiment' is '", previous.value("experiment", std::string()), "', not '",
               fresh.value("experiment", std::string()), "'");
  std::set<std::string> labels, tasks;
  for (const Json& row : fresh.at("rows")) {
    labels.insert(row.at("label").get<std::string>());
    tasks.insert(row.at("task").get<std::string>());
  }
  Json kept = Json::array();
  for (size_t i = 0; i < rows->size(); ++i) {
    const Json& row = (*rows)[i];
    WINNAV_CHECK(row.is_object() && row.contains("label") && row.at("label").is_string(), previousFile, ": rows[", i,
                 "] has no string 'label'");
    const std::string task = row.value("task", std::string("r2r"));
    WINNAV_CHECK(tasks.empty() || tasks.count(task), previousFile, ": rows[", i, "] field 'task' is '", task,
                 "', not the task of the runs collected now");
    if (!labels.count(row.at("label").get<std::string>())) kept.push_back(row);
  }
  for (const Json& row : fresh.at("rows")) kept.push_back(row);
  fresh["rows"] = kept;
  return fresh;
}

namespace {

// The rows of a results file, checked to be an array of objects with a string label.
const Json& labelledRows(const Json& results, const std::string& file) {
  const io::JsonWhere where(file);
  const Json& rows = io::asArray(io::requireField(results, "rows", where), where.field("rows"));
  for (size_t i = 0; i < rows.size(); ++i) {
    const io::JsonWhere at = where.field("rows").element(i);
    WINNAV_CHECK(rows[i].is_object(), at.str(), ": not an object");
    io::asString(io::requireField(rows[i], "label", at), at.field("label"));
    io::asString(io::requireField(rows[i], "split", at), at.field("split"));
  }
  return rows;
}

}  // namespace

Json pickedResultsJson(const std::string& experiment, const std::string& caption, const fs::path& resultsDir,
                       const std::vector<RowPick>& picks) {
  WINNAV_CHECK(!picks.empty(), "results pick: no rows picked");
  Json rows = Json::array();
  std::set<std::tuple<std::string, std::string, std::string>> taken;  // from, label, split
  for (const RowPick& pick : picks) {
    WINNAV_CHECK(pick.split.empty() || std::count(kSplits.begin(), kSplits.end(), pick.split), "results pick: split '",
                 pick.split, "' is not val_seen or val_unseen");
    const fs::path file = resultsDir / (pick.from + ".json");
    WINNAV_CHECK(fs::exists(file), "results pick: ", file.string(), " does not exist");
    const Json source = io::readJsonFile(file);
    std::vector<std::string> labels;
    size_t matched = 0;
    for (const Json& row : labelledRows(source, file.string())) {
      const std::string label = row.at("label").get<std::string>(), split = row.at("split").get<std::string>();
      if (std::find(labels.begin(), labels.end(), label) == labels.end()) labels.push_back(label);
      if (label != pick.label || (!pick.split.empty() && split != pick.split)) continue;
      WINNAV_CHECK(taken.insert({pick.from, label, split}).second, "results pick: ", file.string(), " row '", label,
                   "' (", split, ") is picked twice");
      Json copy = row;
      copy["from"] = pick.from;
      rows.push_back(std::move(copy));
      ++matched;
    }
    if (matched == 0) {
      std::string known;
      for (const std::string& l : labels) known += (known.empty() ? "'" : ", '") + l + "'";
      fail("results pick: ", file.string(), " has no row labelled '", pick.label, "'",
           pick.split.empty() ? "" : " on " + pick.split, " (its labels: ", known.empty() ? "none" : known, ")");
    }
  }
  auto taskOf = [](const Json& row) { return row.value("task", std::string("r2r")); };
  const std::string task = taskOf(rows[0]);
  for (const Json& row : rows) {
    WINNAV_CHECK(taskOf(row) == task, "results pick: row '", row.at("label").get<std::string>(), "' of ",
                 row.at("from").get<std::string>(), ".json is task '", taskOf(row), "' and row '",
                 rows[0].at("label").get<std::string>(), "' is task '", task,
                 "' (one task per results file)");
  }
  return Json{{"experiment", experiment}, {"caption", caption}, {"rows", rows}};
}

void checkPickedRows(const Json& results, const std::string& file, const fs::path& resultsDir) {
  const Json& rows = labelledRows(results, file);
  std::map<std::string, Json> sources;  // FROM -> its results file, rows checked once
  for (size_t i = 0; i < rows.size(); ++i) {
    const Json& row = rows[i];
    if (!row.contains("from")) continue;
    const io::JsonWhere at = io::JsonWhere(file).field("rows").element(i);
    const std::string from = io::asString(row.at("from"), at.field("from"));
    const fs::path sourceFile = resultsDir / (from + ".json");
    if (!sources.count(from)) {
      WINNAV_CHECK(fs::exists(sourceFile), at.field("from").str(), ": ", sourceFile.string(), " does not exist");
      sources[from] = io::readJsonFile(sourceFile);
      labelledRows(sources[from], sourceFile.string());
    }
    Json mine = row;
    mine.erase("from");
    const std::string label = row.at("label").get<std::string>(), split = row.at("split").get<std::string>();
    const Json* theirs = nullptr;
    for (const Json& r : sources[from].at("rows")) {
      if (r.at("label") == label && r.at("split") == split) theirs = &r;
    }
    WINNAV_CHECK(theirs, at.str(), " ('", label, "', ", split, ") was picked from ", sourceFile.string(),
                 ", which no longer has that row; run winnav results pick again");
    WINNAV_CHECK(*theirs == mine, at.str(), " ('", label, "', ", split, ") differs from its source ",
                 sourceFile.string(), " (collected again since it was picked); run winnav results pick again");
  }
}

Json resultsJson(const std::string& experiment, const std::string& caption, const std::vector<RunRecord>& runs) {
  using Key = std::tuple<std::string, std::string, std::string, int32_t, std::string, int32_t, io::Task>;
  std::vector<Key> order;
  std::map<Key, std::vector<const RunRecord*>> groups;
  for (const RunRecord& r : runs) {
    const Key key{r.label, r.agent, r.map, r.grid, r.world, r.iterations, r.task};
    if (!groups.count(key)) order.push_back(key);
    groups[key].push_back(&r);
  }
  Json rows = Json::array();
  for (const Key& key : order) {
    const auto& group = groups[key];
    for (const RunRecord* r : group) {
      WINNAV_CHECK(r->scores == group.front()->scores, "results: the seeds of '", std::get<0>(key),
                   "' are scored at different validations (", group.front()->dir.string(), ": ",
                   group.front()->scoresFrom, "; ", r->dir.string(), ": ", r->scoresFrom,
                   "): give each choice its own label");
    }
    for (const std::string& split : kSplits) {
      const io::Task task = std::get<6>(key);
      Json row{{"label", std::get<0>(key)}, {"world", std::get<4>(key)}, {"task", io::taskName(task)}, {"split", split},
               {"agent", std::get<1>(key)}, {"map", std::get<2>(key)},   {"grid", std::get<3>(key)},
               {"iterations", std::get<5>(key)}};
      Json seeds = Json::array(), dirs = Json::array(), from = Json::array();
      std::map<std::string, std::vector<double>> values;
      double minutes = 0;
      int32_t cores = 0;
      for (const RunRecord* r : group) {
        seeds.push_back(r->seed);
        dirs.push_back(fs::absolute(r->dir).lexically_normal().string());
        from.push_back(r->scoresFrom);
        const train::AgentScores& s = split == "val_seen" ? r->valSeen : r->valUnseen;
        for (const std::string& m : rowMetrics(task)) values[m].push_back(s.get(m));
        minutes += r->minutes;
        cores = std::max(cores, r->cores);
      }
      row["seeds"] = seeds;
      for (const std::string& m : rowMetrics(task)) row[m] = statistics(values[m]);
      // REVERIE: the grounding of the same trajectories by the biggest box, where every seed has it.
      for (const std::string m : {"rgs_biggest", "rgspl_biggest"}) {
        std::vector<double> v;
        for (const RunRecord* r : group) {
          const train::AgentScores& s = split == "val_seen" ? r->valSeen : r->valUnseen;
          for (const auto& [name, value] : s.summary) {
            if (name == m) v.push_back(value);
          }
        }
        if (task == io::Task::kReverie && v.size() == group.size()) row[m] = statistics(v);
      }
      row["minutes"] = minutes / static_cast<double>(group.size());
      row["cores"] = cores;
      row["recipe"] = group.front()->recipe;
      row["runs"] = dirs;
      row["scores_from"] = from;
      rows.push_back(std::move(row));
    }
  }
  return Json{{"experiment", experiment}, {"caption", caption}, {"rows", rows}};
}

namespace {

// The mean ± std of a row's metric {"mean", "std", "values"}.
std::string metricCell(const Json& row, const io::JsonWhere& at, const std::string& metric, int digits) {
  const Json& m = io::requireField(row, metric, at);
  const Json& values = io::asArray(io::requireField(m, "values", at.field(metric)), at.field(metric).field("values"));
  std::vector<double> v;
  for (size_t k = 0; k < values.size(); ++k) v.push_back(io::asFiniteNumber(values[k], at.field(metric).element(k)));
  WINNAV_CHECK(!v.empty(), at.field(metric).str(), ": no values");
  return meanStd(v, digits);
}

std::string captionOf(const Json& results) {
  return results.contains("caption") && results["caption"].is_string() ? results["caption"].get<std::string>() : "";
}

std::string localityMarkdown(const Json& results, const Json& rows, const io::JsonWhere& where) {
  Table table{{"predictor", "scored on", "split", "grid", "epochs", "seeds", "accuracy", "hidden acc", "mIoU",
               "prior-only mIoU", "visible-only mIoU", "minutes", "cores"},
              {}};
  for (size_t i = 0; i < rows.size(); ++i) {
    const Json& row = rows[i];
    const io::JsonWhere at = where.field("rows").element(i);
    auto text = [&](const char* key) { return io::asString(io::requireField(row, key, at), at.field(key)); };
    auto integer = [&](const char* key) { return io::asInt(io::requireField(row, key, at), at.field(key)); };
    WINNAV_CHECK(text("task") == "locality", at.field("task").str(), ": '", text("task"),
                 "', but the file's first row is locality (one task per results file)");
    const int64_t grid = integer("grid");
    table.rows.push_back({text("label"), text("world") + ", " + text("labels"), text("split"),
                          std::to_string(grid) + "×" + std::to_string(grid), std::to_string(integer("epochs")),
                          std::to_string(io::asArray(io::requireField(row, "seeds", at), at.field("seeds")).size()),
                          metricCell(row, at, "accuracy", 1), metricCell(row, at, "hidden_accuracy", 1),
                          metricCell(row, at, "miou", 1), metricCell(row, at, "prior_miou", 1),
                          metricCell(row, at, "visible_miou", 1),
                          fixed(io::asFiniteNumber(io::requireField(row, "minutes", at), at.field("minutes")), 0),
                          std::to_string(integer("cores"))});
  }
  const std::string caption = captionOf(results);
  return (caption.empty() ? "" : caption + "\n\n") + table.markdown();
}

}  // namespace

std::string resultsMarkdown(const Json& results, const std::string& file) {
  const io::JsonWhere where(file);
  const Json& rows = io::asArray(io::requireField(results, "rows", where), where.field("rows"));
  if (!rows.empty() && rows[0].is_object() && rows[0].value("task", std::string()) == "locality") {
    return localityMarkdown(results, rows, where);
  }
  // One task per file: its metrics are the columns.
  io::Task task = io::Task::kR2R;
  if (!rows.empty() && rows[0].contains("task") && rows[0]["task"].is_string()) {
    task = io::parseTask(rows[0]["task"].get<std::string>());
  }
  std::vector<std::string> metrics = rowMetrics(task);
  const bool biggest = task == io::Task::kReverie && !rows.empty() && rows[0].contains("rgs_biggest");
  if (biggest) metrics.push_back("rgs_biggest");
  Table table{{"run", "split", "iterations", "seeds"}, {}};
  for (const std::string& m : metrics) table.header.push_back(m == "rgs_biggest" ? "RGS, biggest box" : metricLabel(m));
  table.header.push_back("minutes");
  table.header.push_back("cores");
  for (size_t i = 0; i < rows.size(); ++i) {
    const Json& row = rows[i];
    const io::JsonWhere at = where.field("rows").element(i);
    const int64_t cores = io::asInt(io::requireField(row, "cores", at), at.field("cores"));  // 0: not recorded
    auto cell = [&](const std::string& metric, int digits) { return metricCell(row, at, metric, digits); };
    const std::string rowTask = row.contains("task") && row["task"].is_string() ? row["task"].get<std::string>() : "r2r";
    WINNAV_CHECK(io::parseTask(rowTask) == task, at.field("task").str(), ": '", rowTask, "', but the file's first row is ",
                 io::taskName(task), " (one task per results file)");
    std::vector<std::string> line{
        io::asString(io::requireField(row, "label", at), at.field("label")),
        io::asString(io::requireField(row, "split", at), at.field("split")),
        std::to_string(io::asInt(io::requireField(row, "iterations", at), at.field("iterations"))),
        std::to_string(io::asArray(io::requireField(row, "seeds", at), at.field("seeds")).size())};
    for (const std::string& m : metrics) {
      // A row rescored under a decoding override has no biggest-box reference: "-", not a number.
      if (m == "rgs_biggest" && !row.contains(m)) {
        line.push_back("-");
        continue;
      }
      line.push_back(cell(m, m == "ne" || m == "tl" ? 2 : 1));
    }
    line.push_back(cores > 0 ? fixed(io::asFiniteNumber(io::requireField(row, "minutes", at), at.field("minutes")), 0)
                             : "-");
    line.push_back(cores > 0 ? std::to_string(cores) : "-");
    table.rows.push_back(std::move(line));
  }
  const std::string caption = captionOf(results);
  return (caption.empty() ? "" : caption + "\n\n") + table.markdown();
}

ReadmeUpdate updateReadmeTables(const fs::path& readme, const fs::path& resultsDir, bool write) {
  const std::string text = readTextBounded(readme);
  const std::string open = "<!-- results:", close = "<!-- /results:";
  ReadmeUpdate update;
  std::string out;
  size_t pos = 0;
  while (true) {
    const size_t start = text.find(open, pos);
    if (start == std::string::npos) break;
    const size_t nameEnd = text.find(" -->", start);
    WINNAV_CHECK(nameEnd != std::string::npos, readme.string(), ": unterminated results marker at byte ", start);
    const std::string name = text.substr(start + open.size(), nameEnd - start - open.size());
    const std::string closing = close + name + " -->";
    const size_t end = text.find(closing, nameEnd);
    WINNAV_CHECK(end != std::string::npos, readme.string(), ": results block '", name, "' has no ", closing);
    const fs::path file = resultsDir / (name + ".json");
    WINNAV_CHECK(fs::exists(file), readme.string(), ": results block '", name, "': ", file.string(), " is missing");
    const Json results = io::readJsonFile(file);
    checkPickedRows(results, file.string(), resultsDir);
    const std::string body = "\n" + resultsMarkdown(results, file.string());
    const size_t bodyStart = nameEnd + 4;
    if (text.compare(bodyStart, end - bodyStart, body) != 0) update.stale.push_back(name);
    out += text.substr(pos, bodyStart - pos) + body + closing;
    pos = end + closing.size();
    ++update.blocks;
  }
  out += text.substr(pos);
  if (write && !update.stale.empty()) writeFileAtomically(readme, out);
  return update;
}

void drawRunCurves(const fs::path& run, const fs::path& png) {
  const fs::path log = run / "log.jsonl";
  WINNAV_CHECK(fs::exists(log), log.string(), ": missing (not an agent run folder)");
  viz::Curve sr{"val_unseen SR (%)", {}, {30, 90, 200}}, loss{"train loss", {}, {220, 120, 30}};
  int64_t firstIteration = 0, every = 0;
  for (const Json& line : jsonLines(log)) {
    if (!line.contains("val_unseen")) continue;
    const int64_t it = line.value("iteration", int64_t{0});
    if (firstIteration == 0) {
      firstIteration = it;
    } else if (every == 0) {
      every = it - firstIteration;
    }
    sr.values.push_back(line["val_unseen"].value("sr", 0.0));
    loss.values.push_back(line.value("loss", 0.0));
  }
  WINNAV_CHECK(!sr.values.empty(), log.string(), ": no validation line");
  const std::string x = every == 0 || every == firstIteration
                            ? "validation (every " + std::to_string(firstIteration) + " it.)"
                            : "validation (from it. " + std::to_string(firstIteration) + ", every " +
                                  std::to_string(every) + ")";
  viz::drawCurves(sr, loss, x, png);
}

}  // namespace winnav::experiments
