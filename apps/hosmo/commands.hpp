/// @file
/// Verb registration for the hosmo command line.
#pragma once

#include <CLI/CLI.hpp>
#include <functional>
#include <string>
#include <vector>

namespace hosmo::cli {

/// A verb's action, run after parsing; returns the exit code.
using Action = std::function<int()>;

/// Each verb adds its subcommand to `app` and sets `action` when chosen.
void add_simulate(CLI::App& app, Action& action);
void add_identify(CLI::App& app, Action& action);
void add_predict(CLI::App& app, Action& action);
void add_excite(CLI::App& app, Action& action);

/// True when stderr is a terminal (progress is shown only then).
bool stderr_is_terminal();

/// Splits "a,b,c" at commas (an empty string gives one empty item).
std::vector<std::string> split_commas(const std::string& s);

}  // namespace hosmo::cli
