// `boogie`: the one executable of the desktop tools. Each subcommand has --help.
#include <cstdio>
#include <exception>
#include <string>

#include <CLI/CLI.hpp>

#include "busload_command.hpp"
#include "cpg_command.hpp"
#include "export_command.hpp"
#include "fw_command.hpp"
#include "host_command.hpp"
#include "log_command.hpp"
#include "plot_command.hpp"
#include "train_command.hpp"
#include "view_command.hpp"
#include "walk_command.hpp"

int main(int argc, char** argv) {
  CLI::App app("boogie: firmware, simulator and tools for the Boogie hexapod (see README.md)", "boogie");
  app.require_subcommand(1);
  boogie::cli::add_busload_command(app);
  boogie::cli::add_cpg_command(app);
  boogie::cli::add_walk_command(app);
  boogie::cli::add_sim_command(app);
  boogie::cli::add_fw_command(app);
  boogie::cli::add_host_command(app);
  boogie::cli::add_train_command(app);
  boogie::cli::add_eval_command(app);
  boogie::cli::add_export_command(app);
  boogie::cli::add_log_command(app);
  boogie::cli::add_plot_command(app);
  boogie::cli::add_view_command(app);
  std::string known;
  bool is_known = false;
  for (const CLI::App* sub : app.get_subcommands({})) {
    known += (known.empty() ? "" : ", ") + sub->get_name();
    is_known = is_known || (argc > 1 && sub->get_name() == argv[1]);
  }
  if (argc > 1 && argv[1][0] != '-' && !is_known) {
    std::fprintf(stderr, "boogie: error: unknown command '%s' (commands: %s; see --help)\n", argv[1], known.c_str());
    return 2;
  }
  try {
    app.parse(argc, argv);
  } catch (const CLI::CallForHelp& e) {
    return app.exit(e);
  } catch (const CLI::CallForAllHelp& e) {
    return app.exit(e);
  } catch (const CLI::RuntimeError& e) {
    return e.get_exit_code();  // a verdict the command printed itself
  } catch (const CLI::ParseError& e) {
    // One line, naming the problem; --help has the rest.
    std::fprintf(stderr, "boogie: error: %s (see --help)\n", e.what());
    return 2;
  } catch (const std::exception& e) {
    std::fprintf(stderr, "boogie: error: %s\n", e.what());
    return 1;
  }
  return 0;
}
