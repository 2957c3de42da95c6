// winnav: the command-line program. Each command group registers its subcommands and flags
// (Commands.h); main builds the app, dispatches and turns errors into one line and exit code 1.
#include <CLI/CLI.hpp>
#include <iostream>

#include "Commands.h"
#include "winnav/core/Error.h"

namespace {

/// Every option's default in --help. An option bound to a variable, not required, whose help
/// does not already say what leaving it out means (e.g. "default: the number of cores"),
/// shows the variable's initial value the way CLI11 writes it ("--split TEXT=val_unseen").
/// Options whose initial value is empty (an unset path) show nothing.
void showDefaults(CLI::App& app) {
  for (CLI::Option* o : app.get_options()) {
    if (o->get_required() || o->get_type_size() == 0 || !o->get_default_str().empty()) continue;
    if (o->get_description().find("default") != std::string::npos) continue;
    o->capture_default_str();
  }
  for (CLI::App* sub : app.get_subcommands([](CLI::App*) { return true; })) showDefaults(*sub);
}

}  // namespace

int main(int argc, char** argv) {
  using namespace winnav::cli;
  handOverToOtherPrograms(argc, argv);  // `winnav train ...` and the like run in winnav-torch
  // Named, so that usage lines say `winnav` in both programs.
  CLI::App app{"winnav: vision-language navigation with room-locality knowledge", "winnav"};
  app.require_subcommand(1);
  // One line per error, in the same shape as library errors.
  app.failure_message([](const CLI::App*, const CLI::Error& e) {
    return std::string("winnav: error: ") + e.what() + " (see --help)\n";
  });

  // The order of registration is the order --help lists the commands in.
  registerSimCommands(app);
  registerWorldCommands(app);
  registerFeatureCommands(app);
  registerKnowledgeCommands(app);
  registerTextCommands(app);
  registerModelGroups(app);
  auto* bench = app.add_subcommand("bench", "Benchmarks against reference implementations");
  bench->require_subcommand(1);
  registerSimBenches(*bench);
  registerFeatureBench(*bench);
  registerWorldBench(*bench);
  registerModelBenches(*bench);
  showDefaults(app);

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
