// `winnav demo`: the main job (experiments::runDemo); its first steps are the world, features and
// knowledge commands, so the demo shows their reports as they do alone.
#include <unistd.h>

#include <CLI/CLI.hpp>
#include <cstdio>
#include <iostream>

#include "Commands.h"
#include "winnav/core/Error.h"
#include "winnav/experiments/Demo.h"
#include "winnav/experiments/Report.h"

namespace winnav::cli {
namespace {

/// This process's executable: the demo's training runs are its children.
std::filesystem::path selfExecutable() {
  char self[4096];
  const ssize_t n = readlink("/proc/self/exe", self, sizeof self - 1);
  WINNAV_CHECK(n > 0, "demo: cannot find the winnav executable (/proc/self/exe)");
  self[n] = '\0';
  return self;
}

void demo(const experiments::DemoOptions& o) {
  experiments::DemoSteps steps;
  steps.generateWorld = [](const std::filesystem::path& root, uint64_t seed) {
    WorldGenerateOptions w;
    w.out = root.string();
    w.world.seed = seed;
    worldGenerate(w);
  };
  steps.buildFeatures = [](const std::filesystem::path& root, const std::filesystem::path& out) {
    FeaturesBuildOptions f;
    f.data = root.string();
    f.out = out;
    featuresBuild(f);
  };
  steps.buildKnowledge = [](const std::filesystem::path& root) {
    KnowledgeBuildOptions k;
    k.data = root.string();
    knowledgeBuild(k);
  };
  const experiments::DemoResult r = experiments::runDemo(o, steps, selfExecutable(), logLine);
  std::printf("\n%s\n", r.caption.c_str());
  std::cout << r.table.text();
  const char* prefix = o.task == io::Task::kReverie ? "reverie_" : "";
  std::printf("wrote %s/%sresults.md and %sresults.json (%.0f s in all)\n", o.out.c_str(), prefix, prefix, r.seconds);
  // The page to look at: tables, curves, the predictor's maps, episodes on the plans.
  experiments::ReportConfig report;
  report.inputs = {o.out};
  report.out = std::filesystem::path(o.out) / "report";
  report.episodes = 2;
  const experiments::ReportResult page = experiments::writeReport(report, logLine);
  std::printf("report: %s (%d tables, %d pictures and charts)\n", page.html.c_str(), page.tables, page.images);
}

}  // namespace

void registerDemoCommands(CLI::App& app) {
  auto dm = std::make_shared<experiments::DemoOptions>();
  auto* demoCmd = app.add_subcommand(
      "demo", "The main job: world, features, knowledge, predictor, the four agents and the results table");
  demoCmd->add_option("--data", dm->data, "dataset root (default: generate the procedural world)");
  demoCmd->add_option("--out", dm->out, "output folder (world, runs, results.md)");
  demoCmd->add_option("--iterations", dm->iterations, "training iterations per agent (default: 600 on the procedural world, 3000 with --data)")->check(CLI::PositiveNumber);
  demoCmd->add_option("--seeds", dm->seeds, "seeds per agent (mean +- std)")->check(CLI::Range(1, 10));
  demoCmd->add_option("--seed", dm->seed, "first seed")->check(CLI::NonNegativeNumber);
  demoCmd->add_option("--grid", dm->grid, "locality map cells per side, odd (default: 5 on the procedural world, 9 with --data)")
      ->check(CLI::Range(1, 63));
  demoCmd->add_option("--jobs", dm->jobs, "training runs at a time (default: the number of cores)")->check(CLI::Range(1, 64));
  auto task = std::make_shared<std::string>("r2r");
  demoCmd->add_option("--task", *task, "r2r (the main table) | reverie (object grounding)")
      ->check(CLI::IsMember({"r2r", "reverie"}));
  demoCmd->callback([dm, task] {
    dm->task = io::parseTask(*task);
    demo(*dm);
  });
}

}  // namespace winnav::cli
