# The command-line tools, run as a user would: every bad input exits non-zero
# with one line on stderr naming the field.
if(NOT TARGET sfd-simulate)
  return()
endif()
set(PAPER ${PROJECT_SOURCE_DIR}/examples/paper.json)

function(cli_test name)
  cmake_parse_arguments(T "" "TOOL;CONFIG;FROM;TO;ARGS;EXIT;STDERR;STDOUT" "" ${ARGN})
  if(NOT T_TOOL)
    set(T_TOOL sfd-simulate)
  endif()
  set(defs -DEXE=$<TARGET_FILE:${T_TOOL}> -DWORK=${CMAKE_CURRENT_BINARY_DIR}/${T_TOOL}.${name} "-DARGS=${T_ARGS}"
           -DEXIT=${T_EXIT})
  foreach(v CONFIG FROM TO STDERR STDOUT)
    if(DEFINED T_${v})
      list(APPEND defs "-D${v}=${T_${v}}")
    endif()
  endforeach()
  string(REPLACE "sfd-" "" short ${T_TOOL})
  add_test(NAME cli.${short}.${name} COMMAND ${CMAKE_COMMAND} ${defs} -P ${CMAKE_CURRENT_SOURCE_DIR}/expect.cmake)
endfunction()

cli_test(paper CONFIG ${PAPER} ARGS "%CONFIG%|--out-dir|out" EXIT 0
  STDOUT "scenario type1: seed 1.*f_act@400.*paper +0.025 .*conventional .*scenario type2: seed 1.*paper +0.02 .*out/type2.csv, plot: out/type2.svg")
cli_test(missing_file ARGS "no-such-file.json" EXIT 1 STDERR "^sfd-simulate: error: no-such-file.json: cannot open file\n$")
cli_test(malformed_json CONFIG ${PAPER} FROM "\"samples\": 2000," TO "\"samples\": 2000,," ARGS "%CONFIG%" EXIT 1
  STDERR "config.json: malformed JSON")
cli_test(missing_field CONFIG ${PAPER} FROM "\"sample_time\": 0.01," TO "" ARGS "%CONFIG%" EXIT 1
  STDERR "error: sample_time: missing\n$")
cli_test(wrong_size CONFIG ${PAPER} FROM "\"B11\": [0.4, 0.0]" TO "\"B11\": [0.4, 0.0, 1.0]" ARGS "%CONFIG%" EXIT 1
  STDERR "error: plant.B11: expected 2x1 \\(n1 x nu\\), got 3x1\n$")
cli_test(wrong_gain_size CONFIG ${PAPER} FROM "\"L\": [0, 0, 0.1, 0.1]" TO "\"L\": [0, 0.1, 0.1]" ARGS "%CONFIG%"
  EXIT 1 STDERR "error: observers\\[1\\].L: expected 4x1 \\(n x p\\), got 3x1\n$")
cli_test(non_finite CONFIG ${PAPER} FROM "\"mu_l\": 1.0" TO "\"mu_l\": 1e999" ARGS "%CONFIG%" EXIT 1
  STDERR "config.json: not a finite number in the JSON: .*1e999")
cli_test(m1_not_positive CONFIG ${PAPER} FROM "\"m1\": 0.8" TO "\"m1\": 0" ARGS "%CONFIG%" EXIT 1
  STDERR "error: plant.backlash.m1: must be > 0, got 0\n$")
cli_test(D1_negative CONFIG ${PAPER} FROM "\"D1\": 0.05" TO "\"D1\": -0.05" ARGS "%CONFIG%" EXIT 1
  STDERR "error: plant.backlash.D1: must be >= 0, got -0.05\n$")
cli_test(string_for_number CONFIG ${PAPER} FROM "\"D2\": 0.05" TO "\"D2\": \"wide\"" ARGS "%CONFIG%" EXIT 1
  STDERR "error: plant.backlash.D2: must be a number, got \"wide\"\n$")
cli_test(frequency_above_nyquist CONFIG ${PAPER} FROM "\"K1_frequencies\": [20.0, 6.0]" TO "\"K1_frequencies\": [20.0, 600.0]"
  ARGS "%CONFIG%" EXIT 1 STDERR "error: observers\\[0\\].K1_frequencies\\[1\\]: must lie in \\[0, pi/T\\]")
cli_test(unknown_fault CONFIG ${PAPER} FROM "\"f_act\", \"f_sens\"" TO "\"f_act\", \"f_sensor\"" ARGS "%CONFIG%"
  EXIT 1 STDERR "error: scenarios\\[0\\].faults.f_sens: no fault named 'f_sens' in \"faults\"\n$")
cli_test(fault_outside_run CONFIG ${PAPER} FROM "\"to\": 600, \"value\": 0.3" TO "\"to\": 2600, \"value\": 0.3"
  ARGS "%CONFIG%" EXIT 1 STDERR "error: scenarios\\[0\\].faults.f_act\\[0\\].to: must lie in \\[0, 1999\\], got 2600")
cli_test(missing_csv CONFIG ${PAPER} FROM "{\"type\": \"uniform\", \"low\": -0.01, \"high\": 0.01}"
  TO "{\"type\": \"csv\", \"file\": \"absent.csv\", \"column\": \"d3\"}" ARGS "%CONFIG%" EXIT 1
  STDERR "absent.csv: cannot open file\n$")
cli_test(unknown_scenario CONFIG ${PAPER} ARGS "%CONFIG%|--scenario|type3" EXIT 1
  STDERR "error: scenario: no scenario named 'type3' \\(the file has: type1, type2\\)\n$")
cli_test(unknown_disturbance CONFIG ${PAPER} ARGS "%CONFIG%|--off|d9" EXIT 1
  STDERR "error: disturbance: no disturbance named 'd9'\n$")
# The other nonlinearities: each example designs (J) and embeds; their parameters are checked.
foreach(example dead_zone saturation tanh_saturation hysteresis)
  set(EXAMPLE ${PROJECT_SOURCE_DIR}/examples/${example}.json)
  cli_test(example_${example} TOOL sfd-design CONFIG ${EXAMPLE} ARGS "%CONFIG%|-o|g.json|--starts|2" EXIT 0
    STDOUT "J/J\\* = 1\\.00.*rho\\(A~\\)")
  cli_test(example_${example} TOOL sfd-embed CONFIG ${EXAMPLE} ARGS "%CONFIG%|--observer|conventional|-o|o.hpp" EXIT 0)
endforeach()
# Two outputs: the J design falls back to the gain-space gradient search and says there is no bound.
set(EXAMPLE ${PROJECT_SOURCE_DIR}/examples/two_encoder_drive.json)
cli_test(example_two_encoder_drive TOOL sfd-design CONFIG ${EXAMPLE} ARGS "%CONFIG%|-o|g.json|--starts|2" EXIT 0
  STDOUT "method: gain-space gradient.*no bound J\\* \\(J\\* bounds J for one output only; this plant has 2\\)")
cli_test(example_two_encoder_drive TOOL sfd-embed CONFIG ${EXAMPLE} ARGS "%CONFIG%|--observer|conventional|-o|o.hpp" EXIT 0)
set(DEAD_ZONE ${PROJECT_SOURCE_DIR}/examples/dead_zone.json)
cli_test(dead_zone_negative CONFIG ${DEAD_ZONE} FROM "\"right\": 0.5" TO "\"right\": -0.5" ARGS "%CONFIG%" EXIT 1
  STDERR "error: plant.nonlinearity.right: must be >= 0, got -0.5\n$")
cli_test(nonlinearity_unknown CONFIG ${DEAD_ZONE} FROM "\"type\": \"dead_zone\"" TO "\"type\": \"deadzone\"" ARGS "%CONFIG%"
  EXIT 1 STDERR "error: plant.nonlinearity.type: unknown nonlinearity 'deadzone' \\(backlash, dead_zone, saturation")
cli_test(nonlinearity_misspelt CONFIG ${DEAD_ZONE} FROM "\"m_left\"" TO "\"m_lft\"" ARGS "%CONFIG%" EXIT 1
  STDERR "error: plant.nonlinearity.m_lft: unknown key; did you mean 'm_left'\\?\n$")
cli_test(nonlinearity_and_backlash CONFIG ${DEAD_ZONE} FROM "\"nonlinearity\":" TO "\"backlash\": {}, \"nonlinearity\":"
  ARGS "%CONFIG%" EXIT 1 STDERR "error: plant.backlash: give either nonlinearity or backlash, not both\n$")
cli_test(hysteresis_weights CONFIG ${PROJECT_SOURCE_DIR}/examples/hysteresis.json FROM "\"weights\": [0.35, 0.25, 0.2]"
  TO "\"weights\": [0.35, 0.25]" ARGS "%CONFIG%" EXIT 1
  STDERR "error: plant.nonlinearity.weights: has 2 entries, radii has 3\n$")
cli_test(saturation_limits CONFIG ${PROJECT_SOURCE_DIR}/examples/saturation.json FROM "\"upper\": 1.2" TO "\"upper\": -1.2"
  ARGS "%CONFIG%" EXIT 1 STDERR "error: plant.nonlinearity.upper: must be > lower, got -1.2\n$")
cli_test(bad_option ARGS "x.json|--bogus" EXIT 2 STDERR "^sfd-simulate: error: .*--bogus.* \\(see --help\\)\n$")
cli_test(bad_seed CONFIG ${PAPER} ARGS "%CONFIG%|--seed|minus" EXIT 2 STDERR "^sfd-simulate: error: .*seed.*minus")

# sfd-design
cli_test(paper TOOL sfd-design CONFIG ${PAPER} ARGS "%CONFIG%|-o|g.json|--starts|2" EXIT 0
  STDOUT "frequencies: 6.0[0-9]*, 20.0[0-9]* rad/s \\(identified.*J/J\\* = 1.0000.*gains: g.json")
cli_test(given_frequencies TOOL sfd-design CONFIG ${PAPER} ARGS "%CONFIG%|--frequencies|20|6|--starts|1|--method|gain" EXIT 0
  STDOUT "frequencies: 20.0000, 6.0000 rad/s \\(given\\).*method: gain-space")
cli_test(missing_file TOOL sfd-design ARGS "absent.json" EXIT 1 STDERR "^sfd-design: error: absent.json: cannot open file\n$")
cli_test(rho_max_one TOOL sfd-design CONFIG ${PAPER} ARGS "%CONFIG%|--rho-max|1" EXIT 1
  STDERR "^sfd-design: error: rho_max: must lie in \\(0, 1\\), got 1\n$")
cli_test(rho_max_zero TOOL sfd-design CONFIG ${PAPER} ARGS "%CONFIG%|--rho-max|0" EXIT 1
  STDERR "error: rho_max: must lie in \\(0, 1\\), got 0\n$")
cli_test(empty_band TOOL sfd-design CONFIG ${PAPER} ARGS "%CONFIG%|--fault-band|2|1" EXIT 1
  STDERR "error: fault_band: is empty: high \\(1\\) < low \\(2\\)\n$")
# A negative band limit is refused, never read as "up to pi/T" (once a sentinel).
cli_test(negative_disturbance_band TOOL sfd-design CONFIG ${PAPER} FROM "\"fault_band\": [0.0, 1.0]"
  TO "\"fault_band\": [0.0, 1.0], \"disturbance_band\": [0.0, -5.0]" ARGS "%CONFIG%|--frequencies|20|6" EXIT 1
  STDERR "error: disturbance_band: ")
cli_test(zero_budget TOOL sfd-design CONFIG ${PAPER} ARGS "%CONFIG%|--max-evaluations|0" EXIT 1
  STDERR "error: max_evaluations: must be >= 1, got 0\n$")
cli_test(frequency_in_fault_band TOOL sfd-design CONFIG ${PAPER} ARGS "%CONFIG%|--frequencies|20|6|--fault-band|0|7"
  EXIT 1 STDERR "error: fault_band: \\[0, 7\\] rad/s contains the frequency 6 rad/s assigned by K1")
cli_test(unobservable TOOL sfd-design CONFIG ${PAPER} FROM "\"B22\": [0.25, 0.0]" TO "\"B22\": [0.0, 0.0]"
  ARGS "%CONFIG%|--frequencies|20|6" EXIT 1 STDERR "error: plant: \\(Al, C\\) is not observable")
cli_test(bad_method TOOL sfd-design CONFIG ${PAPER} ARGS "%CONFIG%|--method|newton" EXIT 2 STDERR "method")
cli_test(bad_design_section TOOL sfd-design CONFIG ${PAPER} FROM "\"method\": \"pole\"" TO "\"method\": \"fast\""
  ARGS "%CONFIG%" EXIT 1 STDERR "error: design.method: must be \"pole\", \"gain\" or \"gain-gradient\", got \"fast\"\n$")
# The designed gains feed sfd-simulate.
cli_test(with_designed_observer CONFIG ${PAPER}
  ARGS "%CONFIG%|--observer|mine=${PROJECT_SOURCE_DIR}/tests/cli/paper_gains.json|--scenario|type1" EXIT 0
  STDOUT "paper +0.025 +16.92% +9.94%.*mine +0.025 +16.92% +9.94%")
cli_test(observer_bad_spec CONFIG ${PAPER} ARGS "%CONFIG%|--observer|nofile" EXIT 1
  STDERR "error: --observer: expected NAME=GAINS.json, got 'nofile'\n$")
cli_test(recorded_missing_column CONFIG ${PAPER} ARGS "%CONFIG%|--recorded|${PROJECT_SOURCE_DIR}/examples/paper.json|--y-columns|speed"
  EXIT 1 STDERR "error: --u-columns: no column named 'u' in .*paper.json \\(columns found, split at ',': a first row of 1 cell\\(s\\) that are not column names, not quoted: is the file a CSV table\\?\\)\n$")
# Options of another mode are errors, not silently ignored.
cli_test(recorded_option_without_recorded CONFIG ${PAPER} ARGS "%CONFIG%|--u-columns|motor" EXIT 2
  STDERR "--u-columns requires --recorded")
cli_test(recorded_two_scenarios CONFIG ${PAPER} ARGS "%CONFIG%|--recorded|x.csv|--scenario|type1|--scenario|type2"
  EXIT 1 STDERR "error: --scenario: --recorded takes the thresholds of one scenario, 2 given\n$")
cli_test(monte_carlo_out_dir CONFIG ${PAPER} ARGS "%CONFIG%|--monte-carlo|2|--out-dir|mc" EXIT 2 STDERR "excludes")
cli_test(check_ok CONFIG ${PAPER} ARGS "%CONFIG%|--check" EXIT 0
  STDOUT "config.json: ok \\(4 states, 1 output\\(s\\), 2 scenario\\(s\\), 2 observer\\(s\\)\\)\n$")
cli_test(check_with_run_option CONFIG ${PAPER} ARGS "%CONFIG%|--check|--monte-carlo|3" EXIT 2 STDERR "excludes")
cli_test(version CONFIG ${PAPER} ARGS "--version" EXIT 0 STDOUT "^sfd-simulate [0-9]+\\.[0-9]+\\.[0-9]+\n$")
cli_test(recorded_missing_file CONFIG ${PAPER} ARGS "%CONFIG%|--recorded|absent.csv" EXIT 1
  STDERR "error: absent.csv: cannot open file\n$")
cli_test(monte_carlo CONFIG ${PAPER} ARGS "%CONFIG%|--monte-carlo|4|--threads|2|--scenario|type1" EXIT 0
  STDOUT "scenario type1: 4 runs, seeds 1..4.*paper .*f_act@400 +delay")
cli_test(rms_window CONFIG ${PAPER} ARGS "%CONFIG%|--rms-window|10|--scenario|type1" EXIT 0 STDOUT "paper +0.025 ")

# sfd-embed: an observer as a firmware header.
cli_test(paper TOOL sfd-embed CONFIG ${PAPER} ARGS "%CONFIG%|--observer|paper|-o|paper.hpp" EXIT 0
  STDOUT "paper.hpp: observer 'paper' \\(n = 4, m = 4\\), float arrays in namespace sfd_observer")
cli_test(from_gains_file TOOL sfd-embed CONFIG ${PAPER}
  ARGS "%CONFIG%|--gains|${PROJECT_SOURCE_DIR}/tests/cli/paper_gains.json|--double|--namespace|designed" EXIT 0
  STDOUT "observer.hpp: observer 'paper_gains' \\(n = 4, m = 4\\), double arrays in namespace designed")
cli_test(unknown_observer TOOL sfd-embed CONFIG ${PAPER} ARGS "%CONFIG%|--observer|mine" EXIT 1
  STDERR "^sfd-embed: error: --observer: no observer named 'mine' in .*config.json\n$")
cli_test(bad_namespace TOOL sfd-embed CONFIG ${PAPER} ARGS "%CONFIG%|--namespace|2fast" EXIT 1
  STDERR "^sfd-embed: error: namespace: '2fast' is not a usable C\\+\\+ identifier")
cli_test(keyword_namespace TOOL sfd-embed CONFIG ${PAPER} ARGS "%CONFIG%|--namespace|int" EXIT 1
  STDERR "^sfd-embed: error: namespace: 'int' is not a usable C\\+\\+ identifier")
cli_test(unstable TOOL sfd-embed CONFIG ${PAPER} FROM "\"L\": [0, 0, 0.1, 0.1]" TO "\"L\": [0, 0, 3, 3]"
  ARGS "%CONFIG%|--observer|conventional" EXIT 1 STDERR "error: observer: rho\\(A~\\) = .* the observer's error diverges")
cli_test(negative_seed CONFIG ${PAPER} ARGS "%CONFIG%|--seed|-1" EXIT 2 STDERR "^sfd-simulate: error: .*seed.*-1")
cli_test(unstable_warned CONFIG ${PAPER} FROM "\"L\": [0, 0, 0.1, 0.1]" TO "\"L\": [0, 0, 3, 3]"
  ARGS "%CONFIG%|--check" EXIT 0 STDERR "^sfd-simulate: warning: observer 'conventional': rho\\(A~\\) = [0-9.]+ >= 1")
cli_test(not_a_float TOOL sfd-embed CONFIG ${PAPER} FROM "0.5821, 0.05009" TO "1e39, 0.05009" ARGS "%CONFIG%" EXIT 1
  STDERR "^sfd-embed: error: K4: entry \\(0,0\\) = 1e\\+39 does not fit in float \\(use --double\\)\n$")
cli_test(missing_gains_file TOOL sfd-embed CONFIG ${PAPER} ARGS "%CONFIG%|--gains|absent.json" EXIT 1
  STDERR "^sfd-embed: error: .*absent.json")
cli_test(both_sources TOOL sfd-embed CONFIG ${PAPER} ARGS "%CONFIG%|--observer|paper|--gains|g.json" EXIT 2
  STDERR "excludes")
cli_test(design_header TOOL sfd-design CONFIG ${PAPER} ARGS "%CONFIG%|--frequencies|20|6|--starts|1|-q|--header|d.hpp"
  EXIT 0 STDOUT "header: d.hpp")

# The detection objective: trained on some seeds, evaluated on others, shifted scenario too.
cli_test(detection TOOL sfd-design CONFIG ${PAPER}
  ARGS "%CONFIG%|--frequencies|20|6|--objective|detection|--starts|1|--max-evaluations|60|--train-seeds|101|--eval-seeds|1|2|-q"
  EXIT 0 STDOUT "detection objective: 10 training runs \\(2 scenarios x seeds 101; each scenario also at 4 drawn onsets, one seed each\\).*evaluation: mean over seeds 1..2 \\(training used 101\\).*seen scenarios +type1 +type2 .*observer +missed +false +missed +false +sum +f_act@400 +f_sens@1200 +f_act@201 +f_sens@1001\n +paper \\(printed\\) +13.75% +9.74% +17.00% +9.83% +50.32\n +paper .*J-optimal .*detection .*one fault alone +type1/f_act +type1/f_sens +type2/f_act +type2/f_sens .*unseen +type1\\+150 +type2\\+150 .*f_act@351.*unseen: the scenarios with fault onsets moved by 150 samples.*random onsets \\(20 sets\\) +type1 +type2 +sum over the sets\n +observer +missed +false +missed +false +mean +min +max +p95\n +paper .*detection +[0-9.]+% .*random onsets: in each set.*residuals \\(seed 1\\): gains.type1.svg, gains.type2.svg")
# Without --train-seeds the training is the expectation over the output noise d3, and no seed.
cli_test(detection_expected TOOL sfd-design CONFIG ${PAPER}
  ARGS "%CONFIG%|--frequencies|20|6|--objective|detection|--starts|1|--max-evaluations|40|--free-zero-pairs|0|--eval-seeds|1|2|-q"
  EXIT 0 STDOUT "detection objective: 10 training runs \\(2 scenarios x no seed: rates expected over the output noise, half-width 0.01; each scenario also at 4 drawn onsets\\).*training: missed \\+ false.* type1 .*evaluation: mean over seeds 1..2 \\(training used no seed\\).*\n +detection +[0-9.]+% +[0-9.]+% +[0-9.]+% +[0-9.]+% +[0-9.]+ .*the detection design's sum is [0-9.]+ % of paper's \\(unseen [0-9.]+ %, random onsets [0-9.]+ %\\)")
# Detection options without the detection objective would be ignored: they are errors.
cli_test(detection_option_without_detection TOOL sfd-design CONFIG ${PAPER} ARGS "%CONFIG%|--free-zero-pairs|1|-q"
  EXIT 1 STDERR "--free-zero-pairs: applies to --objective detection only")
cli_test(detection_weights TOOL sfd-design CONFIG ${PAPER}
  ARGS "%CONFIG%|--frequencies|20|6|--objective|detection|--starts|1|--max-evaluations|40|--free-zero-pairs|0|--eval-seeds|1|--false-weight|3|-q"
  EXIT 0 STDOUT "training: 1 x missed \\+ 3 x false, mean over runs = [0-9.]+ points")
cli_test(detection_weights_both_zero TOOL sfd-design CONFIG ${PAPER}
  ARGS "%CONFIG%|--frequencies|20|6|--objective|detection|--starts|1|--missed-weight|0|--false-weight|0|-q"
  EXIT 1 STDERR "weights: must be >= 0 and not both 0")
cli_test(detection_deterministic TOOL sfd-design CONFIG ${PAPER} FROM "\"type\": \"uniform\", \"low\": -0.01, \"high\": 0.01" TO "\"type\": \"off\""
  ARGS "%CONFIG%|--frequencies|20|6|--objective|detection|--starts|1|--max-evaluations|40|--free-zero-pairs|0|--eval-seeds|1|--train-onsets|0|-q"
  EXIT 0 STDOUT "detection objective: 2 training runs \\(2 scenarios x no seed: no random disturbance\\), the J design and 1 seeded start")
cli_test(detection_expected_with_seeds TOOL sfd-design CONFIG ${PAPER}
  ARGS "%CONFIG%|--objective|detection|--train-noise|expected|--train-seeds|7" EXIT 1
  STDERR "^sfd-design: error: --train-seeds: needs --train-noise seeds \\(expected training uses no seed\\)\n$")
# Noise that drives the plant (d1 made random) passes the backlash: no closed form, so seeds again.
cli_test(detection_process_noise TOOL sfd-design CONFIG ${PAPER} FROM "{\"type\": \"sine\", \"amplitude\": 1.0, \"frequency\": 20.0}" TO "{\"type\": \"uniform\", \"low\": -1, \"high\": 1}"
  ARGS "%CONFIG%|--frequencies|20|6|--objective|detection|--starts|1|--max-evaluations|20|--free-zero-pairs|0|--eval-seeds|1|--train-onsets|0|-q"
  EXIT 0 STDOUT "note: a random disturbance drives the plant, so training uses noise seeds 101..106 instead of the expectation over output noise.*12 training runs \\(2 scenarios x seeds 101..106\\)")
cli_test(detection_process_noise_shared_seed TOOL sfd-design CONFIG ${PAPER} FROM "{\"type\": \"sine\", \"amplitude\": 1.0, \"frequency\": 20.0}" TO "{\"type\": \"uniform\", \"low\": -1, \"high\": 1}"
  ARGS "%CONFIG%|--frequencies|20|6|--objective|detection|--starts|1|--eval-seeds|101|-q" EXIT 1
  STDERR "error: --eval-seeds: seed 101 is also a training seed")
cli_test(detection_shared_seed TOOL sfd-design CONFIG ${PAPER}
  ARGS "%CONFIG%|--objective|detection|--train-seeds|3|4|--eval-seeds|1|2|3" EXIT 1
  STDERR "^sfd-design: error: --eval-seeds: seed 3 is also a training seed: training and evaluation never share seeds\n$")
cli_test(detection_needs_threshold_rule TOOL sfd-design CONFIG ${PAPER} FROM "\"threshold\": 0.025" TO "\"threshold\": {\"max_factor\": 1.2}"
  ARGS "%CONFIG%|--frequencies|20|6|--starts|1|--objective|detection|-q" EXIT 1
  STDERR "error: scenarios.type1.threshold: the detection objective needs a fixed threshold r_t or a false_rate in every scenario\n$")
# A target false-alarm rate: each design's r_t is where a fault-free run of type 1 alarms at 5 %.
cli_test(detection_false_rate TOOL sfd-design CONFIG ${PAPER} FROM "\"threshold\": 0.025" TO "\"threshold\": {\"false_rate\": 0.05}"
  ARGS "%CONFIG%|--frequencies|20|6|--objective|detection|--starts|1|--max-evaluations|40|--free-zero-pairs|0|--eval-seeds|1|2|-q"
  EXIT 0 STDOUT "training: .* type1 [0-9.]+%/[0-9.]+%, type2 [0-9.]+%/[0-9.]+%; at the target false rate, r_t: type1 0[.][0-9]+\n")

# Training on other disturbance phases too; their seeds never meet the evaluation seeds.
cli_test(detection_train_phases TOOL sfd-design CONFIG ${PAPER}
  ARGS "%CONFIG%|--frequencies|20|6|--objective|detection|--starts|1|--max-evaluations|20|--free-zero-pairs|0|--train-phases|2|--eval-seeds|1|--train-onsets|0|-q"
  EXIT 0 STDOUT "detection objective: 4 training runs \\(2 scenarios x 2 phase sets x no seed.*type1 phases 1001 ")
cli_test(detection_train_onsets_shared_seed TOOL sfd-design CONFIG ${PAPER}
  ARGS "%CONFIG%|--frequencies|20|6|--objective|detection|--eval-seeds|2008|-q" EXIT 1
  STDERR "^sfd-design: error: --eval-seeds: seed 2008 also draws training phases \\(--train-onsets uses seeds 2001 to 2008\\)")
# Seeded training draws no onsets unless asked; asked, each copy runs at one seed in turn.
cli_test(detection_seeded_onsets TOOL sfd-design CONFIG ${PAPER}
  ARGS "%CONFIG%|--frequencies|20|6|--objective|detection|--starts|1|--max-evaluations|20|--free-zero-pairs|0|--train-seeds|101|102|--train-onsets|2|--eval-seeds|1|--onset-sets|2|-q"
  EXIT 0 STDOUT "detection objective: 8 training runs \\(2 scenarios x seeds 101..102; each scenario also at 2 drawn onsets, one seed each\\).* type1[-+][0-9]+ phases 2001 seed 101 [0-9.]+%/[0-9.]+%, type1[-+][0-9]+ phases 2002 seed 102 .*random onsets \\(2 sets\\)")
cli_test(train_onsets_without_detection TOOL sfd-design CONFIG ${PAPER} ARGS "%CONFIG%|--train-onsets|2|-q"
  EXIT 1 STDERR "--train-onsets: applies to --objective detection only")
# Monte Carlo at random onsets: the statistics over the onset sets, and their JSON.
cli_test(random_onsets CONFIG ${PAPER} ARGS "%CONFIG%|--monte-carlo|3|--random-onsets|4|--scenario|type1|--summary-json|mc.json"
  EXIT 0 STDOUT "^scenario type1 at 4 random onset sets \\(shifts -200..599\\) x seeds 1..3, drawn disturbance phases, [0-9.]+ s
 +observer +missed %: mean \\[min, max\\] p95 +false %: mean \\[min, max\\] p95
 +paper +[0-9.]+ \\[[0-9.]+, [0-9.]+\\] [0-9.]+ +[0-9.]+ \\[[0-9.]+, [0-9.]+\\] [0-9.]+
 +conventional .*statistics over the onset sets of each set's mean over the seeds
$")
cli_test(random_onsets_needs_monte_carlo CONFIG ${PAPER} ARGS "%CONFIG%|--random-onsets|4" EXIT 2 STDERR "--random-onsets requires --monte-carlo")
cli_test(random_onsets_and_phases CONFIG ${PAPER} ARGS "%CONFIG%|--monte-carlo|2|--random-onsets|4|--random-phases" EXIT 2 STDERR "excludes")
cli_test(detection_train_phases_shared_seed TOOL sfd-design CONFIG ${PAPER}
  ARGS "%CONFIG%|--frequencies|20|6|--objective|detection|--train-phases|3|--eval-seeds|1002|-q" EXIT 1
  STDERR "^sfd-design: error: --eval-seeds: seed 1002 also draws training phases")
# Strict keys: a misspelt key is an error naming its path and the nearest known key.
cli_test(misspelt_design_key CONFIG ${PAPER} FROM "\"peaks\": 2" TO "\"peak\": 2" ARGS "%CONFIG%" EXIT 1
  STDERR "^sfd-simulate: error: design.peak: unknown key; did you mean 'peaks'\\?\n$")
cli_test(misspelt_signal_key CONFIG ${PAPER} FROM "\"amplitude\": 1.0" TO "\"amplitde\": 1.0" ARGS "%CONFIG%" EXIT 1
  STDERR "^sfd-simulate: error: disturbances\\[0\\].signal.amplitde: unknown key; did you mean 'amplitude'\\?\n$")
cli_test(key_of_another_signal_type CONFIG ${PAPER} FROM "\"low\": -0.01, \"high\": 0.01}" TO "\"low\": -0.01, \"high\": 0.01, \"amplitude\": 3}"
  ARGS "%CONFIG%" EXIT 1 STDERR "^sfd-simulate: error: disturbances\\[2\\].signal.amplitude: unknown key\n$")
cli_test(misspelt_plant_key CONFIG ${PAPER} FROM "\"mu_l\": 1.0" TO "\"mu_L\": 1.0" ARGS "%CONFIG%" EXIT 1
  STDERR "^sfd-simulate: error: plant.mu_L: unknown key; did you mean 'mu_l'\\?\n$")
cli_test(unknown_top_key CONFIG ${PAPER} FROM "\"transient\": 200" TO "\"units\": \"Hz\", \"transient\": 200" ARGS "%CONFIG%"
  EXIT 1 STDERR "^sfd-simulate: error: units: unknown key\n$")

# sfd-discretize
cli_test(closed_form TOOL sfd-discretize CONFIG ${PROJECT_SOURCE_DIR}/tests/cli/integrator_block.json ARGS "%CONFIG%|-T|0.1"
  EXIT 0 STDOUT "\"A\": \\[\\[1, 0.1\\],\n +\\[0, 1\\]\\],\n +\"B\": \\[\\[0.005\\],\n +\\[0.1\\]\\]")
cli_test(misspelt_key TOOL sfd-discretize CONFIG ${PROJECT_SOURCE_DIR}/tests/cli/integrator_block.json FROM "\"B\"" TO "\"b\""
  ARGS "%CONFIG%|-T|0.1" EXIT 1 STDERR "^sfd-discretize: error: b: unknown key; did you mean 'B'\\?\n$")
cli_test(bad_sample_time TOOL sfd-discretize CONFIG ${PROJECT_SOURCE_DIR}/tests/cli/integrator_block.json ARGS "%CONFIG%|-T|-1"
  EXIT 1 STDERR "^sfd-discretize: error: sample_time: must be finite and > 0, got -1\n$")

# Ctrl-C: SIGINT during the J design and during the detection design; SIGTERM
# (a scheduler's stop) the same way.
foreach(kind j detection terminate)
  set(signal INT)
  set(delay 3)
  if(kind STREQUAL "detection")
    set(args "-o|g.json|--frequencies|20|6|--starts|2|--objective|detection|--detection-search|cobyla|--max-evaluations|1000000|-q")  # minutes
    set(expect "detection objective: .* start\\(s\\): stopped")
    set(delay 8)  # past the J design and the training runs, also on a loaded machine
  else()
    set(args "-o|g.json|--frequencies|20|6|--starts|100000|-q")
    set(expect "stopped during start [0-9]+ of 100000 at rho_max = 0\\.99; the best design found so far is kept")
  endif()
  if(kind STREQUAL "terminate")
    set(signal TERM)
  endif()
  add_test(NAME cli.design.interrupt_${kind} COMMAND ${CMAKE_COMMAND} -DEXE=$<TARGET_FILE:sfd-design> -DCONFIG=${PAPER}
           -DWORK=${CMAKE_CURRENT_BINARY_DIR}/sfd-design.interrupt_${kind} "-DARGS=${args}" -DDELAY=${delay}
           "-DEXPECT=${expect}" -DSIGNAL=${signal} -P ${CMAKE_CURRENT_SOURCE_DIR}/interrupt.cmake)
  set_tests_properties(cli.design.interrupt_${kind} PROPERTIES SKIP_REGULAR_EXPRESSION "SKIPPED:" TIMEOUT 120)
endforeach()
# 60 frequencies (124 states): SIGINT during the setup of the first search ends it
# with 130 and "stopped", not with exit 4 "no feasible design" after the whole ladder.
set(sixty "")
foreach(i RANGE 0 59)
  math(EXPR tenths "20 + 5 * ${i}")
  math(EXPR whole "${tenths} / 10")
  math(EXPR frac "${tenths} % 10")
  string(APPEND sixty "|${whole}.${frac}")
endforeach()
add_test(NAME cli.design.interrupt_large COMMAND ${CMAKE_COMMAND} -DEXE=$<TARGET_FILE:sfd-design> -DCONFIG=${PAPER}
         -DWORK=${CMAKE_CURRENT_BINARY_DIR}/sfd-design.interrupt_large "-DARGS=-o|g.json|-q|--frequencies${sixty}"
         -DDELAY=2 "-DEXPECT=stopped before any start reached a design; nothing written" -DNO_GAINS=ON
         -P ${CMAKE_CURRENT_SOURCE_DIR}/interrupt.cmake)
set_tests_properties(cli.design.interrupt_large PROPERTIES SKIP_REGULAR_EXPRESSION "SKIPPED:" TIMEOUT 120)
# A time budget stops the searches like SIGINT; the best design is evaluated and written, exit 5
# (in the J design or the detection design, as fast as the machine is: both end so).
cli_test(max_time TOOL sfd-design CONFIG ${PAPER} ARGS "%CONFIG%|--objective|detection|--frequencies|20|6|--max-time|1|-q|-o|g.json"
  EXIT 5 STDOUT "stopped.*gains: g.json" STDERR "^sfd-design: stopped at --max-time; the best design so far is written\n$")
cli_test(max_time_nan TOOL sfd-design CONFIG ${PAPER} ARGS "%CONFIG%|--max-time|nan" EXIT 2
  STDERR "^sfd-design: error: --max-time: must be a finite number, got 'nan'")

# Every error path of the command lines: exit code and message.
cli_test(help ARGS "--help" EXIT 0 STDOUT "Usage: sfd-simulate")
cli_test(no_config ARGS "" EXIT 2 STDERR "^sfd-simulate: error: config is required \\(see --help\\)\n$")
cli_test(observer_empty_name CONFIG ${PAPER} ARGS "%CONFIG%|--observer|=g.json" EXIT 1
  STDERR "^sfd-simulate: error: --observer: expected NAME=GAINS.json, got '=g.json'\n$")
cli_test(unwritable_out_dir CONFIG ${PAPER} ARGS "%CONFIG%|--out-dir|config.json/out|--scenario|type1" EXIT 1
  STDERR "^sfd-simulate: error: config.json/out/type1.csv: cannot create directory config.json/out: ")
cli_test(help TOOL sfd-design ARGS "--help" EXIT 0 STDOUT "Usage: sfd-design")
cli_test(zero_starts TOOL sfd-design CONFIG ${PAPER} ARGS "%CONFIG%|--starts|0" EXIT 2 STDERR "^sfd-design: error: --starts: ")
cli_test(unknown_identify_with TOOL sfd-design CONFIG ${PAPER} FROM "\"identify_with\": \"conventional\""
  TO "\"identify_with\": \"nobody\"" ARGS "%CONFIG%" EXIT 1
  STDERR "^sfd-design: error: design.identify_with: no observer named 'nobody'\n$")
cli_test(too_many_peaks TOOL sfd-design CONFIG ${PAPER} ARGS "%CONFIG%|--peaks|900" EXIT 1
  STDERR "^sfd-design: error: design.peaks: the residual of 'conventional' shows only [0-9]+ peaks outside the fault band, 900 asked\n$")
cli_test(infeasible TOOL sfd-design CONFIG ${PAPER}
  ARGS "%CONFIG%|--frequencies|20|6|--method|gain|--rho-max|0.05|--starts|1|--max-evaluations|2" EXIT 4
  STDERR "^sfd-design: error: no feasible design \\(")
cli_test(unwritable_output TOOL sfd-design CONFIG ${PAPER} ARGS "%CONFIG%|--frequencies|20|6|--starts|1|-o|config.json/g.json"
  EXIT 1 STDERR "^sfd-design: error: config.json/g.json: cannot create directory config.json: ")
cli_test(help TOOL sfd-embed ARGS "--help" EXIT 0 STDOUT "Usage: sfd-embed")
cli_test(missing_file TOOL sfd-embed ARGS "absent.json" EXIT 1 STDERR "^sfd-embed: error: absent.json: cannot open file\n$")
# Recorded mode: a seed or scenario for the rule's thresholds is refused beside thresholds given.
cli_test(recorded_seed_with_threshold CONFIG ${PAPER} ARGS "%CONFIG%|--recorded|none.csv|--threshold|0.02|--seed|3"
  EXIT 1 STDERR "error: --seed: sets the thresholds by the scenario's rule; --threshold or --thresholds gives them instead\n$")
# Out-of-range and repeated values are refused before any work, never clamped.
cli_test(seed_beyond_64_bits CONFIG ${PAPER} ARGS "%CONFIG%|--seed|18446744073709551616" EXIT 2
  STDERR "--seed: a seed is a whole number in \\[0, 18446744073709551615\\], got '18446744073709551616'")
cli_test(seed_negative CONFIG ${PAPER} ARGS "%CONFIG%|--seed|-1" EXIT 2 STDERR "a seed is a whole number")
cli_test(eval_seeds_repeated TOOL sfd-design CONFIG ${PAPER} ARGS "%CONFIG%|--objective|detection|--eval-seeds|3|3"
  EXIT 1 STDERR "error: --eval-seeds: '3' is given twice\n$")
cli_test(missed_weight_nan TOOL sfd-design CONFIG ${PAPER} ARGS "%CONFIG%|--objective|detection|--missed-weight|nan"
  EXIT 2 STDERR "--missed-weight: must be a finite number, got 'nan'")
cli_test(shift_beyond_run TOOL sfd-design CONFIG ${PAPER} ARGS "%CONFIG%|--objective|detection|--shift|1000000"
  EXIT 1 STDERR "error: --shift: moves the fault of scenario 'type2' starting at sample 1400 to 1001400, after the run's last sample 1999: the largest shift that keeps every fault onset inside the run is 599\n$")
# A configuration that never ends is refused at a bound, not read until memory runs out; a folder is no file.
cli_test(config_never_ends ARGS "/dev/zero" EXIT 1 STDERR "error: /dev/zero: is larger than 64 MiB: not a configuration, gains or thresholds file\n$")
cli_test(config_is_a_folder ARGS "." EXIT 1 STDERR "is a folder, not a file\n$")
# A statistic no run has (no fault confirmed within the run) is "-" with the reason, never nan.
cli_test(monte_carlo_no_confirmation CONFIG ${PAPER} ARGS "%CONFIG%|--monte-carlo|3|--consecutive|3000|-s|type1" EXIT 0
  STDOUT "3000 in a row - \\(in no run\\)")

# The last hostile sweep (issue "Nothing lost, round two"): a column the header names
# twice is ambiguous, a log with no row past the transient has nothing to judge, and an
# unstable observer has no index (J would print inf or nan).
cli_test(recorded_duplicate_column CONFIG ${PAPER}
  ARGS "%CONFIG%|--recorded|${CMAKE_CURRENT_SOURCE_DIR}/duplicate_column.csv|--threshold|0.02|--recorded-out|r.csv"
  EXIT 1 STDERR "error: --u-columns: column 'u' appears twice in .*duplicate_column.csv \\(columns 2 and 3\\)")
cli_test(recorded_no_rows CONFIG ${PAPER}
  ARGS "%CONFIG%|--recorded|${CMAKE_CURRENT_SOURCE_DIR}/header_only.csv|--threshold|0.02|--recorded-out|r.csv"
  EXIT 1 STDERR "header_only.csv: has 0 data row\\(s\\), none after the transient of 200 samples: nothing to evaluate")
cli_test(unstable_has_no_index TOOL sfd-analyze CONFIG ${PAPER} FROM "\"L\": [0, 0, 0.1, 0.1]" TO "\"L\": [0, 0, 50, 50]"
  ARGS "%CONFIG%|--observer|conventional" EXIT 0
  STDOUT "H-,F    = not defined \\(rho\\(A~\\) >= 1: unstable\\)\nJ = not defined \\(rho\\(A~\\) >= 1: unstable\\), J\\* = 11.466753 at")

# Several outputs: the J design by gradient has no bound J* to stop at, so it starts 32
# times unless the command line or the file says how often (docs/method.md §4.6).
cli_test(several_outputs_start_32_times TOOL sfd-design CONFIG ${EXAMPLE} ARGS "%CONFIG%|-o|g.json|-q"
  EXIT 0 STDOUT "gain-space gradient \\(nonsmooth BFGS\\), 32 start\\(s\\), seed 1")
cli_test(several_outputs_file_starts TOOL sfd-design CONFIG ${EXAMPLE}
  FROM "\"frequencies\": [9, 60]" TO "\"frequencies\": [9, 60], \"starts\": 3" ARGS "%CONFIG%|-o|g.json|-q"
  EXIT 0 STDOUT "gain-space gradient \\(nonsmooth BFGS\\), 3 start\\(s\\), seed 1")
