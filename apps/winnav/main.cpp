// winnav: the command-line program. Parses flags into option structs and calls Commands.
#include <CLI/CLI.hpp>
#include <iostream>

#include "Commands.h"
#include "winnav/core/Error.h"

int main(int argc, char** argv) {
  using namespace winnav::cli;
  CLI::App app{"winnav: vision-language navigation with room-locality knowledge"};
  app.require_subcommand(1);
  // One line per error, in the same shape as library errors.
  app.failure_message([](const CLI::App*, const CLI::Error& e) {
    return std::string("winnav: error: ") + e.what() + " (see --help)\n";
  });

  auto* sim = app.add_subcommand("sim", "Matterport3D-exact simulator tools");
  sim->require_subcommand(1);
  InspectOptions inspect;
  auto* inspectCmd = sim->add_subcommand(
      "inspect", "Print the navigable locations and candidates of a state as JSON");
  inspectCmd->add_option("--data", inspect.data, "dataset root (default ../shared/data/mp3d)");
  inspectCmd->add_option("--scan", inspect.scan, "scan id")->required();
  inspectCmd->add_option("--viewpoint", inspect.viewpoint, "viewpoint id")->required();
  inspectCmd->add_option("--heading", inspect.headingRad, "heading, radians")->required();
  inspectCmd->add_option("--elevation", inspect.elevationRad, "elevation, radians")->required();
  inspectCmd->callback([&] { simInspect(inspect); });

  auto* agent = app.add_subcommand("agent", "Run agents");
  agent->require_subcommand(1);
  AgentRunOptions run;
  auto* runCmd = agent->add_subcommand("run", "Run a rule-based or trained agent and write a submission");
  runCmd->add_option("--run", run.run, "run folder of winnav train: run its best.pt (instead of --agent)");
  runCmd->add_option("--map", run.map, "override the run's map source: predicted | gt | random | random-dir")
      ->check(CLI::IsMember({"predicted", "gt", "random", "random-dir"}));
  runCmd->add_option("--agent", run.agent, "shortest | random | stop")
      ->check(CLI::IsMember({"shortest", "random", "stop"}));
  runCmd->add_option("--data", run.data, "dataset root (default ../shared/data/mp3d)");
  runCmd->add_option("--task", run.task, "r2r | reverie")->check(CLI::IsMember({"r2r", "reverie"}));
  runCmd->add_option("--split", run.split, "split name");
  runCmd->add_option("--seed", run.seed, "random seed")->check(CLI::NonNegativeNumber);
  runCmd->add_option("--out", run.out, "submission file to write")->required();
  runCmd->callback([&] { agentRun(run); });

  EvalOptions ev;
  auto* evalCmd = app.add_subcommand("eval", "Score a submission with the official metrics");
  evalCmd->add_option("--data", ev.data, "dataset root (default ../shared/data/mp3d)");
  evalCmd->add_option("--task", ev.task, "r2r | reverie")->check(CLI::IsMember({"r2r", "reverie"}));
  evalCmd->add_option("--split", ev.split, "split name");
  evalCmd->add_option("--preds", ev.preds, "submission file")->required();
  evalCmd->add_flag("--json", ev.json, "print one JSON object instead of a table");
  evalCmd->add_option("--per-episode", ev.perEpisode, "write per-instruction metrics (JSONL)");
  evalCmd->callback([&] { evaluate(ev); });

  BaselinesOptions base;
  auto* baseCmd = app.add_subcommand(
      "baselines", "Run every rule-based agent on R2R and REVERIE and print the metric tables");
  baseCmd->add_option("--data", base.data, "dataset root (default ../shared/data/mp3d)");
  baseCmd->add_option("--split", base.split, "split name");
  baseCmd->add_option("--seed", base.seed, "random seed")->check(CLI::NonNegativeNumber);
  baseCmd->add_flag("--json", base.json, "print JSON instead of tables");
  baseCmd->callback([&] { baselines(base); });

  auto* worldCmd = app.add_subcommand("world", "The procedural world: generate, render, draw, compare");
  worldCmd->require_subcommand(1);
  WorldGenerateOptions gen;
  auto* genCmd = worldCmd->add_subcommand("generate", "Generate a procedural world as a dataset root");
  genCmd->add_option("--out", gen.out, "dataset root to write")->required();
  genCmd->add_option("--houses", gen.houses, "number of houses (default: 60 train / 10 val_unseen / 10 test)")
      ->check(CLI::Range(3, 999));
  genCmd->add_option("--seed", gen.seed, "world seed")->check(CLI::NonNegativeNumber);
  genCmd->add_flag("--render", gen.render, "also render every viewpoint's panorama to renders/");
  genCmd->callback([&] { worldGenerate(gen); });
  WorldRenderOptions ren;
  auto* renCmd = worldCmd->add_subcommand("render", "Render a viewpoint's panorama or one view to PNG");
  renCmd->add_option("--data", ren.data, "procedural dataset root")->required();
  renCmd->add_option("--scan", ren.scan, "scan id")->required();
  renCmd->add_option("--viewpoint", ren.viewpoint, "viewpoint id")->required();
  renCmd->add_option("--out", ren.out, "PNG file")->required();
  renCmd->add_option("--view", ren.view, "view index 0..35 (default: all 36 as a panorama)");
  renCmd->add_option("--width", ren.widthPx, "pixels")->check(CLI::Range(8, 4096));
  renCmd->add_option("--height", ren.heightPx, "pixels")->check(CLI::Range(6, 4096));
  renCmd->callback([&] { worldRender(ren); });
  WorldPlanOptions plan;
  auto* planCmd = worldCmd->add_subcommand("plan", "Draw the top-down plan of a house to PNG");
  planCmd->add_option("--data", plan.data, "procedural dataset root")->required();
  planCmd->add_option("--scan", plan.scan, "scan id")->required();
  planCmd->add_option("--out", plan.out, "PNG file")->required();
  planCmd->add_option("--path-id", plan.pathId, "draw this R2R path");
  planCmd->callback([&] { worldPlan(plan); });
  WorldCalibrateOptions cal;
  auto* calCmd = worldCmd->add_subcommand(
      "calibrate", "Compute the room-type statistics of Matterport3D train scans (the generator's asset)");
  calCmd->add_option("--data", cal.data, "Matterport3D dataset root (default ../shared/data/mp3d)");
  calCmd->add_option("--out", cal.out, "JSON file to write")->required();
  calCmd->callback([&] { worldCalibrate(cal); });
  WorldStatsOptions stats;
  auto* statsCmd = worldCmd->add_subcommand(
      "stats", "Room types and adjacency of a world's train houses next to Matterport3D");
  statsCmd->add_option("--data", stats.data, "dataset root")->required();
  statsCmd->add_option("--compare", stats.compare,
                       "reference dataset root (default: the embedded Matterport3D calibration)");
  statsCmd->callback([&] { worldStats(stats); });

  auto* feat = app.add_subcommand("features", "View features: build, train the CNN, inspect, convert");
  feat->require_subcommand(1);
  FeaturesBuildOptions fb;
  auto* fbCmd = feat->add_subcommand("build", "Build view features for every viewpoint of a dataset root");
  fbCmd->add_option("--data", fb.data, "dataset root")->required();
  fbCmd->add_option("--kind", fb.kind, "semantic | cnn")->check(CLI::IsMember({"semantic", "cnn"}));
  fbCmd->add_option("--model", fb.model, "CNN model for --kind cnn (default ROOT/models/cnn.pt, from features train-cnn)");
  fbCmd->add_option("--noise", fb.noise, "semantic sensor noise in [0, 1] (0 = oracle)")->check(CLI::Range(0.0, 1.0));
  fbCmd->add_option("--seed", fb.seed, "noise seed")->check(CLI::NonNegativeNumber);
  fbCmd->add_option("--out", fb.out, "output .hdf5 (or .tsv)")->required();
  fbCmd->callback([&] { featuresBuild(fb); });
  FeaturesTrainOptions ft;
  auto* ftCmd = feat->add_subcommand("train-cnn", "Train the CNN view encoder on a procedural world's train houses");
  ftCmd->add_option("--data", ft.data, "procedural dataset root")->required();
  ftCmd->add_option("--out", ft.out, "model file (MODEL.pt)")->required();
  ftCmd->add_option("--epochs", ft.epochs, "epochs (default: the trainer's)")->check(CLI::Range(1, 1000));
  ftCmd->add_option("--seed", ft.seed, "seed")->check(CLI::NonNegativeNumber);
  ftCmd->callback([&] { featuresTrainCnn(ft); });
  FeaturesEvalOptions fe;
  auto* feCmd = feat->add_subcommand("eval-cnn", "Room-type accuracy (views, panoramas) and object mAP of a CNN");
  feCmd->add_option("--data", fe.data, "procedural dataset root")->required();
  feCmd->add_option("--model", fe.model, "model file (MODEL.pt)")->required();
  feCmd->add_option("--split", fe.split, "split whose houses are evaluated");
  feCmd->callback([&] { featuresEvalCnn(fe); });
  FeaturesInfoOptions fi;
  auto* fiCmd = feat->add_subcommand("info", "Keys, shape, dtype and value statistics of a feature file");
  fiCmd->add_option("file", fi.file, "feature file (.hdf5/.h5/.tsv)")->required();
  fiCmd->callback([&] { featuresInfo(fi); });
  FeaturesConvertOptions fc;
  auto* fcCmd = feat->add_subcommand("convert", "Convert between HDF5 and TSV feature files");
  fcCmd->add_option("in", fc.in, "input file")->required();
  fcCmd->add_option("out", fc.out, "output file")->required();
  fcCmd->callback([&] { featuresConvert(fc); });

  auto* know = app.add_subcommand("knowledge", "Locality Knowledge: rooms, adjacency, locality maps");
  know->require_subcommand(1);
  KnowledgeBuildOptions kb;
  auto* kbCmd = know->add_subcommand("build", "Build the Locality Knowledge of a dataset root");
  kbCmd->add_option("--data", kb.data, "dataset root")->required();
  kbCmd->add_option("--from", kb.from, "labels | images")->check(CLI::IsMember({"labels", "images"}));
  kbCmd->add_option("--model", kb.model, "room classifier for --from images (default ROOT/models/cnn.pt)");
  kbCmd->add_option("--check", kb.check, "image builder's match verification: depth | homography")
      ->check(CLI::IsMember({"depth", "homography"}));
  kbCmd->add_flag("--sweep", kb.sweep, "choose the image builder's thresholds by a sweep on the train houses");
  kbCmd->add_option("--grid", kb.grid, "locality map cells per side (odd)")->check(CLI::Range(1, 63));
  kbCmd->add_option("--cell", kb.cellM, "locality map cell side, metres")->check(CLI::Range(0.05, 10.0));
  kbCmd->add_option("--out", kb.out, "output folder (default ROOT/knowledge)");
  kbCmd->callback([&] { knowledgeBuild(kb); });
  KnowledgeAdjacencyOptions ka;
  auto* kaCmd = know->add_subcommand("adjacency", "Room adjacency heat maps of the train scans (Fig. 2)");
  kaCmd->add_option("--data", ka.data, "dataset root")->required();
  kaCmd->add_option("--compare", ka.compare, "a second dataset root to draw side by side");
  kaCmd->add_option("--out", ka.out, "PNG file")->required();
  kaCmd->callback([&] { knowledgeAdjacency(ka); });
  KnowledgeMapOptions km;
  auto* kmCmd = know->add_subcommand("map", "Draw the locality map of a viewpoint and heading");
  kmCmd->add_option("--data", km.data, "dataset root")->required();
  kmCmd->add_option("--scan", km.scan, "scan id")->required();
  kmCmd->add_option("--viewpoint", km.viewpoint, "viewpoint id")->required();
  kmCmd->add_option("--heading", km.headingRad, "heading, radians")->required();
  kmCmd->add_option("--grid", km.grid, "cells per side (odd)")->check(CLI::Range(1, 63));
  kmCmd->add_option("--cell", km.cellM, "cell side, metres")->check(CLI::Range(0.05, 10.0));
  kmCmd->add_option("--out", km.out, "PNG file")->required();
  kmCmd->callback([&] { knowledgeMap(km); });
  KnowledgeScoreOptions ks;
  auto* ksCmd = know->add_subcommand("score", "Score the image-based builder against the generator's ground truth");
  ksCmd->add_option("--data", ks.data, "procedural dataset root")->required();
  ksCmd->add_option("--model", ks.model, "room classifier (default ROOT/models/cnn.pt)");
  ksCmd->add_option("--split", ks.split, "split whose houses are scored");
  ksCmd->add_option("--check", ks.check, "match verification: depth | homography")
      ->check(CLI::IsMember({"depth", "homography"}));
  ksCmd->callback([&] { knowledgeScore(ks); });

  TokenizeOptions tok;
  auto* tokCmd = app.add_subcommand("tokenize", "BERT WordPiece tokens and ids of an instruction");
  tokCmd->add_option("--vocab", tok.vocab, "vocabulary (default ../shared/data/bert-base-uncased/vocab.txt)");
  tokCmd->add_option("--text", tok.text, "the instruction; - reads one per line from standard input")->required();
  tokCmd->add_option("--max-length", tok.maxLength, "ids per instruction, [CLS] and [SEP] included")
      ->check(CLI::Range(2, 100000));
  tokCmd->callback([&] { tokenize(tok); });

  auto* loc = app.add_subcommand("locality", "The Locality Predictor: train, evaluate, show");
  loc->require_subcommand(1);
  LocalityTrainOptions lt;
  auto* ltCmd = loc->add_subcommand("train", "Train the Locality Predictor on R2R train trajectories");
  ltCmd->add_option("--data", lt.data, "dataset root")->required();
  ltCmd->add_option("--features", lt.features, "feature file, or NAME for ROOT/features/NAME.hdf5");
  ltCmd->add_option("--grid", lt.grid, "locality map cells per side (odd)")->check(CLI::Range(1, 63));
  ltCmd->add_option("--cell", lt.cellM, "cell side, metres")->check(CLI::Range(0.05, 10.0));
  ltCmd->add_option("--grids", lt.grids, "comma-separated grid sizes: one run each into RUN_DIR/gG and one table");
  ltCmd->add_option("--epochs", lt.epochs, "epochs (default: the trainer's)")->check(CLI::Range(1, 1000));
  ltCmd->add_option("--hidden", lt.hidden, "LSTM state size (default: the trainer's)")->check(CLI::Range(1, 8192));
  ltCmd->add_option("--max-train-paths", lt.maxTrainPaths, "use only the first N train paths")
      ->check(CLI::Range(1, 1000000));
  ltCmd->add_option("--seed", lt.seed, "seed")->check(CLI::NonNegativeNumber);
  ltCmd->add_option("--out", lt.out, "run folder")->required();
  ltCmd->add_flag("--resume", lt.resume, "continue the run in --out after its last finished epoch");
  ltCmd->callback([&] { localityTrain(lt); });
  LocalityEvalOptions le;
  auto* leCmd = loc->add_subcommand("eval", "Accuracy, hidden-cell accuracy and mIoU against the two references");
  leCmd->add_option("--data", le.data, "dataset root")->required();
  leCmd->add_option("--run", le.run, "run folder of locality train")->required();
  leCmd->add_option("--split", le.split, "split")->check(CLI::IsMember({"train", "val_seen", "val_unseen"}));
  leCmd->add_option("--features", le.features, "feature file (default: the run's)");
  leCmd->add_flag("--json", le.json, "one JSON object");
  leCmd->callback([&] { localityEval(le); });
  LocalityShowOptions ls;
  auto* lsCmd = loc->add_subcommand("show", "Draw a predicted locality map next to its ground truth");
  lsCmd->add_option("--data", ls.data, "dataset root")->required();
  lsCmd->add_option("--run", ls.run, "run folder of locality train")->required();
  lsCmd->add_option("--scan", ls.scan, "scan")->required();
  lsCmd->add_option("--viewpoint", ls.viewpoint, "viewpoint id")->required();
  lsCmd->add_option("--heading", ls.headingRad, "agent heading, radians (rounded to 30 degrees)");
  lsCmd->add_option("--features", ls.features, "feature file (default: the run's)");
  lsCmd->add_option("--out", ls.out, "output PNG")->required();
  lsCmd->callback([&] { localityShow(ls); });

  TrainOptions tr;
  auto* trainCmd = app.add_subcommand("train", "Train a navigation agent (IL + A2C) into a run folder");
  trainCmd->add_option("--data", tr.data, "dataset root")->required();
  trainCmd->add_option("--features", tr.features, "feature file, or NAME for ROOT/features/NAME.hdf5");
  trainCmd->add_option("--agent", tr.agent, "vlnbert | win-vlnbert | tdstp | win-stp")
      ->check(CLI::IsMember({"vlnbert", "win-vlnbert", "tdstp", "win-stp"}));
  trainCmd->add_option("--map", tr.map, "WIN map source: predicted | gt | random | random-dir")
      ->check(CLI::IsMember({"predicted", "gt", "random", "random-dir"}));
  trainCmd->add_option("--locality", tr.locality, "Locality Predictor run folder (WIN agents)");
  trainCmd->add_option("--profile", tr.profile, "small | paper")->check(CLI::IsMember({"small", "paper"}));
  trainCmd->add_option("--device", tr.device, "cpu | cuda")->check(CLI::IsMember({"cpu", "cuda"}));
  trainCmd->add_option("--iterations", tr.iterations, "training iterations")->check(CLI::PositiveNumber);
  trainCmd->add_option("--validate-every", tr.validateEvery, "iterations between validations")->check(CLI::PositiveNumber);
  trainCmd->add_option("--batch", tr.batchSize, "instructions per iteration")->check(CLI::PositiveNumber);
  trainCmd->add_option("--il-weight", tr.ilWeight, "lambda_IL")->check(CLI::NonNegativeNumber);
  trainCmd->add_option("--rl-weight", tr.rlWeight, "weight of the A2C pass (0: imitation only)")->check(CLI::NonNegativeNumber);
  trainCmd->add_option("--teacher-weight", tr.historyTeacherWeight,
                       "history-teacher loss on sampled rollouts (with --il-weight 0: student forcing)")
      ->check(CLI::NonNegativeNumber);
  trainCmd->add_option("--lr", tr.lr, "AdamW learning rate")->check(CLI::PositiveNumber);
  trainCmd->add_option("--warmup", tr.warmup, "iterations of linear learning-rate warm-up")->check(CLI::NonNegativeNumber);
  trainCmd->add_option("--feature-dropout", tr.featureDropout, "dropout on the view features")->check(CLI::Range(0.0, 0.95));
  trainCmd
      ->add_option("--max-train", tr.maxTrainEpisodes,
                   "use the first train paths up to N instructions (whole paths: a few more)")
      ->check(CLI::NonNegativeNumber);
  trainCmd
      ->add_option("--max-eval", tr.maxEvalEpisodes,
                   "validate on the first paths up to N instructions (whole paths)")
      ->check(CLI::NonNegativeNumber);
  trainCmd->add_option("--vocab", tr.vocab, "WordPiece vocabulary (default: bert-base-uncased)");
  trainCmd->add_option("--text-weights", tr.textWeights, "converted BERT weights for the text encoder");
  trainCmd->add_option("--seed", tr.seed, "random seed")->check(CLI::NonNegativeNumber);
  trainCmd->add_option("--out", tr.out, "run folder")->required();
  trainCmd->add_flag("--resume", tr.resume, "continue the run in --out from its last checkpoint");
  trainCmd->callback([&] { trainAgent(tr); });

  DemoOptions dm;
  auto* demoCmd = app.add_subcommand(
      "demo", "The main job: world, features, knowledge, predictor, the four agents and the results table");
  demoCmd->add_option("--data", dm.data, "dataset root (default: generate the procedural world)");
  demoCmd->add_option("--out", dm.out, "output folder (world, runs, results.md)");
  demoCmd->add_option("--iterations", dm.iterations, "training iterations per agent (default: 600 on the procedural world, 3000 with --data)")->check(CLI::PositiveNumber);
  demoCmd->add_option("--seeds", dm.seeds, "seeds per agent (mean +- std)")->check(CLI::Range(1, 10));
  demoCmd->add_option("--seed", dm.seed, "first seed")->check(CLI::NonNegativeNumber);
  demoCmd->add_option("--grid", dm.grid, "locality map cells per side, odd (default: 5 on the procedural world, 9 with --data)")
      ->check(CLI::Range(1, 63));
  demoCmd->add_option("--jobs", dm.jobs, "training runs at a time (default: the number of cores)")->check(CLI::Range(1, 64));
  demoCmd->callback([&] { demo(dm); });

  auto* bench = app.add_subcommand("bench", "Benchmarks against reference implementations");
  bench->require_subcommand(1);
  BenchOptions benchOpts;
  for (const char* name : {"env", "eval"}) {
    auto* cmd = bench->add_subcommand(
        name, std::string(name) == "env"
                  ? "Batched environment steps/s against a naive environment"
                  : "Evaluator time against Python/networkx, and memory of all 90 scans");
    cmd->add_option("--data", benchOpts.data, "dataset root (default ../shared/data/mp3d)");
    cmd->add_option("--split", benchOpts.split, "R2R split");
    cmd->add_option("--repeats", benchOpts.repeats, "timed passes")->check(CLI::PositiveNumber);
    cmd->add_option("--batch", benchOpts.batchSize, "batch size (env)")->check(CLI::PositiveNumber);
    const std::string which = name;
    cmd->callback([&, which] { which == "env" ? benchEnv(benchOpts) : benchEval(benchOpts); });
  }

  BenchFeaturesOptions benchFeat;
  auto* benchFeatCmd = bench->add_subcommand("features", "Feature store lookup latency and CNN extraction views/s");
  benchFeatCmd->add_option("--features", benchFeat.file, "feature file")->required();
  benchFeatCmd->add_option("--data", benchFeat.data, "procedural dataset root (for --model)");
  benchFeatCmd->add_option("--model", benchFeat.model, "CNN model: also measure extraction views/s");
  benchFeatCmd->add_option("--batch", benchFeat.batchSize, "batch size")->check(CLI::Range(1, 4096));
  benchFeatCmd->callback([&] { benchFeatures(benchFeat); });

  BenchAgentOptions benchAg;
  auto* benchAgCmd = bench->add_subcommand("agent", "Agent step latency (batch 1) and training episodes/s (batch 8)");
  benchAgCmd->add_option("--profile", benchAg.profile, "small | paper")->check(CLI::IsMember({"small", "paper"}));
  benchAgCmd->add_option("--dim", benchAg.dim, "feature size D")->check(CLI::Range(1, 4096));
  benchAgCmd->add_option("--threads", benchAg.threads, "threads")->check(CLI::Range(1, 256));
  benchAgCmd->callback([&] { benchAgent(benchAg); });

  BenchLocalityOptions benchLoc;
  auto* benchLocCmd = bench->add_subcommand("locality", "Locality Predictor step latency (batch 1) and throughput (batch 32)");
  benchLocCmd->add_option("--grid", benchLoc.grid, "grid size (odd)")->check(CLI::Range(1, 63));
  benchLocCmd->add_option("--dim", benchLoc.dim, "feature size D")->check(CLI::Range(1, 4096));
  benchLocCmd->add_option("--threads", benchLoc.threads, "threads")->check(CLI::Range(1, 64));
  benchLocCmd->callback([&] { benchLocality(benchLoc); });

  BenchWorldOptions benchWorldOpts;
  auto* benchWorldCmd = bench->add_subcommand("world", "Houses generated per second and views rendered per second");
  benchWorldCmd->add_option("--houses", benchWorldOpts.houses, "houses to generate")->check(CLI::Range(1, 200));
  benchWorldCmd->add_option("--seed", benchWorldOpts.seed, "world seed")->check(CLI::NonNegativeNumber);
  benchWorldCmd->callback([&] { benchWorld(benchWorldOpts); });

  try {
    app.parse(argc, argv);
  } catch (const CLI::ParseError& e) {
    return app.exit(e);
  } catch (const winnav::Error& e) {
    std::cerr << "winnav: error: " << e.what() << '\n';
    return 1;
  } catch (const std::exception& e) {
    std::cerr << "winnav: error: " << e.what() << '\n';
    return 1;
  }
  return 0;
}
