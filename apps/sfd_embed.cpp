// sfd-embed: write one observer of a system description (or a gains file from
// sfd-design) as a self-contained C++ header for firmware: constexpr arrays of
// the base-zone model and the gains, single precision by default.

#include <cstdio>
#include <exception>
#include <string>

#include <CLI/CLI.hpp>

#include "sfd/error.hpp"
#include "sfd_app/config.hpp"
#include "sfd_app/csv.hpp"
#include "sfd_app/embedded_header.hpp"

int main(int argc, char** argv) {
  CLI::App app{"Write an observer of CONFIG as a C++ header of constexpr arrays (model Al, B, C; gains K1..K4)\n"
               "for firmware that runs sfd::Observer without exceptions or a heap.",
               "sfd-embed"};
  std::string config_path, observer, gains_file, output = "observer.hpp", name_space = "sfd_observer";
  bool use_double = false;
  app.add_option("config", config_path, "system description (JSON)")->required();
  auto* by_name = app.add_option("--observer", observer, "observer of CONFIG to export (default: the first)");
  app.add_option("--gains", gains_file, "export the gains in this file (sfd-design's output) instead")
      ->excludes(by_name);
  app.add_option("-o,--output", output, "header to write")->capture_default_str();
  app.add_option("--namespace", name_space, "C++ namespace of the arrays")->capture_default_str();
  app.add_flag("--double", use_double, "double-precision arrays (default: float)");
  try {
    app.parse(argc, argv);
  } catch (const CLI::CallForHelp& e) {
    return app.exit(e);
  } catch (const CLI::ParseError& e) {
    std::fprintf(stderr, "sfd-embed: error: %s (see --help)\n", e.what());
    return 2;
  }

  try {
    auto config = sfd::app::load_config(config_path);
    std::string origin;
    if (!gains_file.empty()) {
      sfd::app::add_observer_from_file(config, "--gains", gains_file);
      observer = "--gains";
      origin = "From " + config_path + " with the gains of " + gains_file + ".";
    }
    const sfd::app::ObserverSpec* chosen = nullptr;
    for (const auto& o : config.observers)
      if (observer.empty() || o.name == observer) {
        chosen = &o;
        break;
      }
    if (!chosen) throw sfd::Error("--observer", "no observer named '" + observer + "' in " + config_path);
    if (origin.empty()) origin = "From " + config_path + ", observer '" + chosen->name + "'.";
    sfd::app::EmbeddedHeaderOptions options;
    options.name_space = name_space;
    options.single_precision = !use_double;
    options.origin = origin;
    const std::string text = sfd::app::embedded_observer_header(config.plant, config.sample_time, chosen->gains, options);
    sfd::app::write_file_atomically(output, text);
    std::printf("%s: observer '%s' (n = %lld, m = %lld), %s arrays in namespace %s\n", output.c_str(),
                chosen->name.c_str(), static_cast<long long>(chosen->gains.K3.rows()),
                static_cast<long long>(chosen->gains.K1.rows()), use_double ? "double" : "float", name_space.c_str());
    return 0;
  } catch (const sfd::Error& e) {
    std::fprintf(stderr, "sfd-embed: error: %s\n", e.what());
    return 1;
  } catch (const std::exception& e) {
    std::fprintf(stderr, "sfd-embed: error: %s\n", e.what());
    return 3;
  }
}
