// tt-calibrate: identifies the rig from a recording (README.md is the contract). Parse, read, identify, write.
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <fstream>

#include <nlohmann/json.hpp>
#include <spdlog/spdlog.h>

#include "tt/calibrate/recording_reader.hpp"
#include "tt/calibration/calibration.hpp"
#include "tt/cli/args.hpp"
#include "tt/core/mechanism_file.hpp"
#include "tt/dynamics/model.hpp"

namespace {

constexpr const char* kUsage = R"(usage: tt-calibrate RECORDING.mcap [--nominal FILE] [--rig-out FILE] [--report FILE]
                    [--condition-max N] [--relative-std-max F] [--allow-ill-conditioned] [--gravity on|off]
                    [--validate OTHER.mcap]
       tt-calibrate --excitation [--duration S] [--nominal FILE] [--report FILE] [--noise-length M]
                    [--noise-force N]

Identifies the rig's spring stiffnesses (per spring), spring damping, platform mass (with anything fixed at its
centroid) and inertia, and the servo actuators' stiffness and damping from a tt-record recording of
tt/rig/state and tt/ik/command (tt/twin/truth is never read). Writes a rig file that tt-twin and
tt-rig-emulator load (--mechanism) and a JSON report (parameters: nominal, estimate, std; condition numbers,
residuals, samples used).
  --nominal FILE         the nominal rig file the fit starts from (default $TT_MECHANISM_FILE, else the paper's
                         rig); its geometry and limits are taken as known
  --rig-out FILE         the calibrated rig file (default RECORDING with .rig.json)
  --report FILE          the report (default RECORDING with .calibration.json; '-' for stdout)
  --condition-max N      condition number above which the problem is ill-conditioned (default 1e4)
  --relative-std-max F   a parameter whose std exceeds F x its estimate is not identified (default 0.05)
  --allow-ill-conditioned  write the rig file even when not every parameter is identified
  --gravity on|off       default: as the recording's tt/rig/description says
  --validate OTHER.mcap  predict another recording of the same rig (a trajectory the fit did not see) with the
                         nominal and with the calibrated model, from its first measured state, commands applied
                         as the lockstep twin applies them; the report's "validation" gives both rms errors
--excitation designs the excitation goal instead (tt::calibration::excitation_path: three sines in x, y, z, faded
in and out, about 0,0,0.5): checks it against the nominal rig's limits and identifies the nominal rig's own
simulated run of it with the given sensor noise (default 1e-5 m, 0.5 N), and reports the path, the limits it
reaches, the condition numbers and the standard deviations a run of it can expect (report to stdout by default).
Exit status: 0 every parameter identified; 3 ill-conditioned (report written, rig file only with
--allow-ill-conditioned); 4 no usable data or an actuator model it does not identify (report written);
1 bad options or a file that cannot be read or is not an MCAP recording of a rig.
)";

std::filesystem::path with_suffix(const std::filesystem::path& p, const std::string& suffix) {
  std::filesystem::path out = p;
  out.replace_extension();
  out += suffix;
  return out;
}

nlohmann::ordered_json number_or_null(double v) { return std::isfinite(v) ? nlohmann::ordered_json(v) : nullptr; }

nlohmann::ordered_json parameters_json(const tt::calibration::Result& res) {
  nlohmann::ordered_json params = nlohmann::ordered_json::array();
  for (const auto& e : res.parameters) {
    params.push_back({{"name", tt::calibration::to_string(e.parameter)},
                      {"unit", tt::calibration::unit_of(e.parameter)},
                      {"nominal", e.nominal},
                      {"estimate", e.estimate},
                      {"std", number_or_null(e.std)},
                      {"identified", e.identified}});
  }
  return params;
}

int exit_status(tt::calibration::Status status) {
  switch (status) {
    case tt::calibration::Status::ok: return 0;
    case tt::calibration::Status::ill_conditioned: return 3;
    default: return 4;
  }
}

void write_text(const std::string& path, const std::string& text) {
  if (path == "-") {
    std::fwrite(text.data(), 1, text.size(), stdout);
    return;
  }
  std::ofstream out(path);
  out << text;
  if (!out) throw std::runtime_error(path + ": cannot be written");
  spdlog::info("report {}", path);
}

// --excitation: the goal's design report.
int run_excitation(tt::cli::Args& args) {
  const char* env_mechanism = std::getenv("TT_MECHANISM_FILE");
  const std::string nominal_file = args.string("--nominal", env_mechanism ? env_mechanism : "");
  tt::calibration::Excitation x;
  x.duration = args.positive("--duration", x.duration);
  if (x.duration < 2.0 * x.fade) throw std::invalid_argument("--duration: must be at least twice the fade (3 s)");
  const double noise_length = args.positive("--noise-length", 1e-5);
  const double noise_force = args.positive("--noise-force", 0.5);
  const std::string report_out = args.string("--report", "-");
  args.finish();
  tt::dynamics::Model nominal{};
  if (!nominal_file.empty()) tt::dynamics::apply(tt::load_rig_file(nominal_file), nominal);
  tt::calibration::Options options;
  options.on_iteration = [](int i, double cost, double sl, double sf) {
    spdlog::info("output-error iteration {}: weighted cost {:.6g}, fitted noise {:.3g} m, {:.3g} N", i, cost, sl, sf);
  };
  const tt::calibration::ExcitationDesign d =
      tt::calibration::design_excitation(nominal, x, noise_length, noise_force, options);
  const tt::calibration::Result& res = d.identification;
  spdlog::info("excitation: {}: {}", tt::calibration::to_string(res.status), res.message);
  nlohmann::ordered_json violations = nlohmann::ordered_json::array();
  for (const auto& v : d.violations) violations.push_back(tt::describe(v));
  const auto v3 = [](const tt::Vec3& v) { return nlohmann::ordered_json{v[0], v[1], v[2]}; };
  const nlohmann::ordered_json report = {
      {"excitation",
       {{"center_m", v3(x.center)}, {"amplitude_m", v3(x.amplitude)}, {"frequency_hz", v3(x.frequency)},
        {"phase_rad", v3(x.phase)}, {"duration_s", x.duration}, {"fade_s", x.fade}}},
      {"limits",
       {{"inside", d.violations.empty()}, {"violations", violations}, {"length_min_m", v3(d.length_min)},
        {"length_max_m", v3(d.length_max)}, {"rate_max_m_s", d.rate_max},
        {"acceleration_max_m_s2", d.acceleration_max}}},
      {"sensor_noise", {{"length_m", noise_length}, {"force_n", noise_force}}},
      {"status", tt::calibration::to_string(res.status)},
      {"message", res.message},
      {"condition_number",
       {{"platform", number_or_null(res.condition_number_platform)},
        {"actuator", number_or_null(res.condition_number_actuator)},
        {"limit", options.condition_max}}},
      {"parameters", parameters_json(res)}};
  write_text(report_out, report.dump(2) + "\n");
  return exit_status(res.status);
}

// Prediction error of `model` on a recording: rms over every measurement of its first segment.
struct PredictionError {
  bool ok{false};
  std::string message;
  double length_rms{0}, force_rms{0};
  std::size_t samples{0};
};

PredictionError prediction_error(const tt::dynamics::Model& model, const tt::calibration::Recording& rec,
                                 const tt::dynamics::State& initial) {
  PredictionError out;
  const tt::calibration::Prediction p = tt::calibration::predict(model, rec, initial);
  out.ok = p.ok;
  out.message = p.message;
  // The prediction's instants are measurement instants, in order: match them to the measurements by time.
  std::size_t m = 0;
  double sl = 0, sf = 0;
  for (std::size_t j = 0; j < p.t.size(); ++j) {
    while (m < rec.measurements.size() && rec.measurements[m].t < p.t[j]) ++m;
    if (m == rec.measurements.size()) break;
    sl += (rec.measurements[m].length - p.length[j]).squaredNorm();
    sf += (rec.measurements[m].force - p.force[j]).squaredNorm();
    ++out.samples;
    ++m;
  }
  if (out.samples > 0) {
    out.length_rms = std::sqrt(sl / (3.0 * static_cast<double>(out.samples)));
    out.force_rms = std::sqrt(sf / (3.0 * static_cast<double>(out.samples)));
  }
  return out;
}

nlohmann::ordered_json validation(const std::string& path, const tt::dynamics::Model& nominal,
                                  const tt::dynamics::Model& calibrated) {
  const tt::calibrate::LoadedRecording other = tt::calibrate::read_recording(path);
  const std::optional<tt::dynamics::State> init = tt::calibration::initial_state(nominal, other.recording);
  if (!init) throw std::runtime_error(path + ": no usable measurement to validate on");
  const PredictionError before = prediction_error(nominal, other.recording, *init);
  const PredictionError after = prediction_error(calibrated, other.recording, *init);
  if (!before.ok || !after.ok)
    throw std::runtime_error(path + ": the prediction failed: " + (before.ok ? after.message : before.message));
  spdlog::info("validation on {}: force rms nominal {:.4g} N, calibrated {:.4g} N; length rms {:.3g} m, {:.3g} m",
               path, before.force_rms, after.force_rms, before.length_rms, after.length_rms);
  return {{"recording", path},
          {"samples", after.samples},
          {"nominal", {{"force_rms_n", before.force_rms}, {"length_rms_m", before.length_rms}}},
          {"calibrated", {{"force_rms_n", after.force_rms}, {"length_rms_m", after.length_rms}}},
          {"force_error_ratio", after.force_rms > 0 ? before.force_rms / after.force_rms : 0.0}};
}

int run(int argc, char** argv) {
  std::vector<std::string> argument_list(argv + 1, argv + argc);
  // The recording comes first (the usage line); everything after it is options.
  std::optional<std::string> recording_argument;
  if (!argument_list.empty() && !argument_list.front().starts_with("-")) {
    recording_argument = argument_list.front();
    argument_list.erase(argument_list.begin());
  }
  tt::cli::Args args(argument_list);
  if (args.help()) {
    std::printf("%s", kUsage);
    return 0;
  }
  if (!recording_argument && args.flag("--excitation")) return run_excitation(args);
  const char* env_mechanism = std::getenv("TT_MECHANISM_FILE");
  const std::string nominal_file = args.string("--nominal", env_mechanism ? env_mechanism : "");
  const std::optional<std::string> rig_out_option = args.value("--rig-out");
  const std::optional<std::string> report_option = args.value("--report");
  tt::calibration::Options options;
  options.condition_max = args.positive("--condition-max", options.condition_max);
  options.relative_std_max = args.positive("--relative-std-max", options.relative_std_max);
  const bool allow_ill = args.flag("--allow-ill-conditioned");
  const std::optional<std::string> gravity_option = args.value("--gravity");
  const std::optional<std::string> validate_option = args.value("--validate");
  if (gravity_option && *gravity_option != "on" && *gravity_option != "off")
    throw std::invalid_argument("--gravity: expected on or off");
  args.finish();
  if (!recording_argument) throw std::invalid_argument("expected RECORDING.mcap first (see --help)");
  const std::filesystem::path recording_path = *recording_argument;
  const std::filesystem::path rig_out = rig_out_option ? std::filesystem::path(*rig_out_option) : with_suffix(recording_path, ".rig.json");
  const std::string report_out = report_option ? *report_option : with_suffix(recording_path, ".calibration.json").string();

  tt::dynamics::Model nominal{};
  std::optional<tt::ActuatorParams> file_actuator;
  if (!nominal_file.empty()) {
    const tt::RigFile file = tt::load_rig_file(nominal_file);
    tt::dynamics::apply(file, nominal);
    file_actuator = file.model.actuator;
  }
  const tt::calibrate::LoadedRecording loaded = tt::calibrate::read_recording(recording_path);
  for (const auto& p : loaded.problems) spdlog::warn("{}: {}", recording_path.string(), p);
  spdlog::info("{}: {} rig states ({} while enabled), {} commands; rig {}", recording_path.string(), loaded.states,
               loaded.states_enabled, loaded.commands,
               loaded.rig.described ? loaded.rig.backend + ", " + tt::to_string(loaded.rig.actuator_kind) + " actuators"
                                    : "not described in the recording");
  // Known, not identified: the actuator model's kind and gravity (the recording's description says them).
  if (!file_actuator && loaded.rig.described) nominal.actuator.kind = loaded.rig.actuator_kind;
  nominal.gravity = gravity_option ? *gravity_option == "on" : loaded.rig.gravity;
  if (loaded.rig.gravity) nominal.gravity_acceleration = loaded.rig.gravity_acceleration;

  options.on_iteration = [](int i, double cost, double sl, double sf) {
    spdlog::info("output-error iteration {}: weighted cost {:.6g}, fitted noise {:.3g} m, {:.3g} N", i, cost, sl, sf);
  };
  const tt::calibration::Result res = tt::calibration::identify(nominal, loaded.recording, options);
  spdlog::info("{}: {}", tt::calibration::to_string(res.status), res.message);

  const bool write_rig = res.status == tt::calibration::Status::ok ||
                         (allow_ill && res.status == tt::calibration::Status::ill_conditioned);
  nlohmann::ordered_json report;
  report["recording"] = recording_path.string();
  report["status"] = tt::calibration::to_string(res.status);
  report["message"] = res.message;
  report["actuator_model"] = tt::to_string(nominal.actuator.kind);
  report["gravity"] = nominal.gravity;
  report["condition_number"] = {{"platform", number_or_null(res.condition_number_platform)},
                                {"actuator", number_or_null(res.condition_number_actuator)},
                                {"limit", options.condition_max}};
  report["residual_rms"] = {{"length_m", res.residual_rms_length},
                            {"force_n", res.residual_rms_force},
                            {"actuator_regression_n", res.residual_rms_actuator}};
  report["samples_used"] = res.samples_used;
  report["residual_samples"] = res.residual_samples;
  report["iterations"] = res.iterations;
  report["parameters"] = parameters_json(res);
  report["payload_mass_kg"] = {{"estimate", res.model.total_mass() - nominal.total_mass()},
                               {"note", "mass above the nominal: a payload fixed at the centroid and a heavier "
                                        "plate cannot be told apart"}};
  report["not_identified_by_design"] = {
      "inertia_zz (moves with inertia_xx + inertia_yy)", "products of inertia (kept nominal)",
      "hydraulic valve gain, position gain, friction (not implemented)", "geometry d, D and the limits (known)"};
  if (validate_option && !res.parameters.empty()) report["validation"] = validation(*validate_option, nominal, res.model);
  report["rig_file"] = write_rig ? nlohmann::ordered_json(rig_out.string()) : nullptr;

  if (write_rig) {
    std::ofstream out(rig_out);
    out << tt::rig_file_to_json(tt::dynamics::rig_file_of(res.model),
                                "Calibrated by tt-calibrate from " + recording_path.filename().string() +
                                    " (report: " + std::filesystem::path(report_out).filename().string() + ")");
    if (!out) throw std::runtime_error(rig_out.string() + ": cannot be written");
    spdlog::info("rig file {}", rig_out.string());
  }
  write_text(report_out, report.dump(2) + "\n");
  return exit_status(res.status);
}

}  // namespace

int main(int argc, char** argv) {
  try {
    return run(argc, argv);
  } catch (const std::exception& e) {
    spdlog::error("{}", e.what());
    return 1;
  }
}
