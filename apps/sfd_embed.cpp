// sfd-embed: write one observer of a system description (or a gains file from
// sfd-design) as a self-contained C++ header for firmware: constexpr arrays of
// the base-zone model and the gains, single precision by default.

#include <cstdio>
#include <exception>
#include <filesystem>
#include <string>

#include "sfd/error.hpp"
#include "sfd_app/arguments.hpp"
#include "sfd_app/config.hpp"
#include "sfd_app/csv.hpp"
#include "sfd_app/output_file.hpp"
#include "sfd_app/embedded_header.hpp"
#include "sfd_app/summary.hpp"
#include "sfd/error_dynamics.hpp"
#include "sfd/plant.hpp"
#include "sfd/stability.hpp"

using sfd::app::ExitCode;
using sfd::app::status;

int main(int argc, char** argv) {
  sfd::app::EmbedArguments a;
  const auto parsed = sfd::app::parse_embed_arguments(argc, argv, a);
  if (!parsed.run()) {
    std::fputs(parsed.message.c_str(), parsed.exit_code == 0 ? stdout : stderr);
    return parsed.exit_code;
  }
  sfd::app::install_cleanup_handlers();
  const std::string& config_path = a.config;
  std::string observer = a.observer;

  try {
    if (a.summary_json == "-" || a.output == "-") sfd::app::keep_stdout_for_data();
    for (const auto& input : {a.config, a.gains})
      for (const auto& output : {a.output, a.summary_json})
        if (!input.empty() && !output.empty()) sfd::app::check_not_input(output, input, "the output");
    std::vector<std::filesystem::path> written{a.output};
    if (!a.summary_json.empty()) written.push_back(a.summary_json);
    sfd::app::check_distinct_outputs(written);
    auto config = sfd::app::load_config(config_path);
    std::string origin;
    if (!a.gains.empty()) {
      observer = sfd::app::name_from_file(a.gains);  // the observer is named after its gains file
      sfd::app::add_observer_from_file(config, observer, a.gains);
      origin = "From " + config_path + " with the gains of " + a.gains + ".";
    }
    if (const auto note = sfd::app::mu_l_note(config); !note.empty()) std::fprintf(stderr, "sfd-embed: %s\n", note.c_str());
    const sfd::app::ObserverSpec* chosen = nullptr;
    for (const auto& o : config.observers)
      if (observer.empty() || o.name == observer) {
        chosen = &o;
        break;
      }
    if (!chosen) throw sfd::Error("--observer", "no observer named '" + observer + "' in " + config_path);
    if (origin.empty()) origin = "From " + config_path + ", observer '" + chosen->name + "'.";
    sfd::app::EmbeddedHeaderOptions options;
    options.name_space = a.name_space;
    options.single_precision = !a.use_double;
    options.origin = origin;
    options.output_scales = config.output_scales;
    const auto header = sfd::app::embedded_observer_header(config.plant, config.sample_time, chosen->gains, options);
    if (!header.note.empty()) std::fprintf(stderr, "sfd-embed: note: %s\n", header.note.c_str());
    sfd::app::OutputSet outputs;  // the header and its summary together, or neither
    outputs.write(a.output, header.text);
    std::printf("%s: observer '%s' (n = %lld, m = %lld), %s arrays in namespace %s%s\n", a.output.c_str(),
                chosen->name.c_str(), static_cast<long long>(chosen->gains.K3.rows()),
                static_cast<long long>(chosen->gains.K1.rows()), a.use_double ? "double" : "float", a.name_space.c_str(),
                header.free_directions ? (", re-centred along " + std::to_string(header.free_directions) +
                                          " free direction(s)").c_str() : "");
    if (!a.summary_json.empty()) {
      auto j = sfd::app::summary_head("sfd-embed");
      j.update({{"header", a.output},
                {"observer", chosen->name},
                {"n", chosen->gains.K3.rows()},
                {"m", chosen->gains.K1.rows()},
                {"precision", a.use_double ? "double" : "float"},
                {"namespace", a.name_space},
                {"free_directions", header.free_directions},
                {"rho", sfd::spectral_radius(sfd::error_dynamics(sfd::nominal_model(config.plant), chosen->gains).A)},
                {"sample_time", config.sample_time}});
      outputs.write(a.summary_json, j.dump(2) + "\n");
    }
    outputs.commit();
    return status(ExitCode::Done);
  } catch (const sfd::Error& e) {
    std::fputs(sfd::app::error_line("sfd-embed", e.what()).c_str(), stderr);
    return status(ExitCode::BadInput);
  } catch (const std::exception& e) {
    std::fputs(sfd::app::error_line("sfd-embed", e.what()).c_str(), stderr);
    return status(ExitCode::Unexpected);
  }
}
