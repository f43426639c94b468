#include "tt/dds/logging.hpp"

#include <cstdlib>
#include <stdexcept>
#include <string>
#include <string_view>

#include <fastdds/dds/log/Log.hpp>
#include <spdlog/sinks/stdout_color_sinks.h>
#include <spdlog/spdlog.h>

namespace tt {
namespace {

// Fast DDS logs to stdout by default, which would mix its messages into the data output of CLI tools.
class SpdlogConsumer final : public eprosima::fastdds::dds::LogConsumer {
 public:
  explicit SpdlogConsumer(std::shared_ptr<spdlog::logger> logger) : logger_{std::move(logger)} {}

  void Consume(const eprosima::fastdds::dds::Log::Entry& entry) override {
    using Log = eprosima::fastdds::dds::Log;
    auto level = entry.kind == Log::Kind::Error     ? spdlog::level::err
                 : entry.kind == Log::Kind::Warning ? spdlog::level::warn
                                                    : spdlog::level::debug;
    const char* category = entry.context.category != nullptr ? entry.context.category : "";
    // With DDS Security (the secure profile), Fast DDS 2.9 warns "No key material yet" for every protected
    // submessage it receives while one of its writers has no matched reader yet (tt/health usually has none):
    // hundreds a second, and no fault. Kept at debug level.
    if (entry.message == "No key material yet" && std::string_view{category} == "SECURITY_CRYPTO") level = spdlog::level::debug;
    logger_->log(level, "fastdds [{}] {}", category, entry.message);
  }

 private:
  std::shared_ptr<spdlog::logger> logger_;
};

spdlog::level::level_enum level_from_env() {
  const char* text = std::getenv("TT_LOG_LEVEL");
  if (text == nullptr || *text == '\0') return spdlog::level::info;
  const std::string name{text};
  const auto level = spdlog::level::from_str(name);
  // from_str answers "off" for anything it does not know; accept "off" only when asked for.
  if (level == spdlog::level::off && name != "off") {
    throw std::invalid_argument("TT_LOG_LEVEL: unknown level '" + name +
                                "' (expected trace, debug, info, warn, error, critical or off)");
  }
  return level;
}

}  // namespace

std::shared_ptr<spdlog::logger> make_process_logger(std::string_view process_name) {
  const std::string name{process_name};
  if (auto existing = spdlog::get(name)) return existing;

  auto logger = spdlog::stderr_color_mt(name);
  logger->set_pattern("%Y-%m-%dT%H:%M:%S.%e %^%-5l%$ [%n] %v");
  logger->set_level(level_from_env());
  logger->flush_on(spdlog::level::warn);
  spdlog::set_default_logger(logger);

  using Log = eprosima::fastdds::dds::Log;
  Log::ClearConsumers();
  Log::RegisterConsumer(std::make_unique<SpdlogConsumer>(logger));
  Log::SetVerbosity(logger->level() <= spdlog::level::debug ? Log::Kind::Info : Log::Kind::Warning);
  return logger;
}

}  // namespace tt
