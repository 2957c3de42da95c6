#pragma once
// Binds the fields a config declares once (core/Fields.h) to CLI11 flags: one option per field
// that names a flag, with the field's help, its default (the struct's value) shown in --help,
// its range checked at parse time, and an enum field's names as the allowed values.
#include <CLI/CLI.hpp>

#include <filesystem>
#include <string>
#include <type_traits>

#include "winnav/core/EnumNames.h"
#include "winnav/core/Fields.h"

namespace winnav::cli {

/// A CLI11 check of a field's range, saying it as the config's own messages do.
inline CLI::Validator rangeCheck(const Field& f, bool integral) {
  return CLI::Validator(
      [f, integral](std::string& text) -> std::string {
        double v = 0;
        try {
          size_t used = 0;
          v = std::stod(text, &used);
          if (used != text.size()) throw std::invalid_argument(text);
        } catch (const std::exception&) {
          return "'" + text + "' is not a number";
        }
        return f.contains(v) ? std::string() : "must be " + f.rangeText(integral) + ", got " + text;
      },
      f.rangeText(integral));
}

/// Adds a flag for every field of `config` that has one; parsing writes into `config`.
template <typename Config>
void addConfigFlags(CLI::App* cmd, Config& config) {
  Config::fields(config, [&](const Field& f, auto& value) {
    if (f.cliFlag[0] == '\0') return;
    using T = std::decay_t<decltype(value)>;
    if constexpr (std::is_enum_v<T>) {
      cmd->add_option_function<std::string>(
             f.cliFlag, [&value, f](const std::string& s) { value = parseEnum<T>(s, f.cliFlag, "value"); }, f.help)
          ->check(CLI::IsMember(enumNames<T>()))
          ->default_str(enumName(value));
    } else if constexpr (std::is_same_v<T, std::filesystem::path>) {
      cmd->add_option_function<std::string>(
             f.cliFlag, [&value](const std::string& s) { value = s; }, f.help)
          ->default_str(value.string());
    } else if constexpr (std::is_same_v<T, bool>) {
      cmd->add_flag(f.cliFlag, value, f.help);
    } else {
      CLI::Option* opt = cmd->add_option(f.cliFlag, value, f.help)->capture_default_str();
      if constexpr (std::is_arithmetic_v<T>) {
        if (f.bounded()) opt->check(rangeCheck(f, std::is_integral_v<T>));
        if constexpr (std::is_unsigned_v<T>) opt->check(CLI::NonNegativeNumber);
      }
    }
  });
}

}  // namespace winnav::cli
