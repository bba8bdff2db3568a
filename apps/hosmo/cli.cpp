/// @file
/// hosmo's command line as a library call (run_main), so that tests drive
/// every verb in-process.  Exit codes: 0 ok, 2 bad input or usage, 1 failure.
#include <sys/stat.h>
#include <unistd.h>

#include <CLI/CLI.hpp>
#include <algorithm>
#include <cctype>
#include <charconv>
#include <cmath>
#include <cstdint>
#include <cstdio>
#include <exception>
#include <iostream>
#include <string>
#include <system_error>
#include <utility>
#include <vector>

#include "commands.hpp"
#include "hosmo/core/error.hpp"
#include "hosmo/core/residual.hpp"
#include "hosmo/io/csv.hpp"
#include "hosmo/io/output.hpp"
#include "hosmo/io/robot.hpp"
#include "parallel.hpp"

namespace hosmo::cli {
bool stderr_is_terminal() { return ::isatty(STDERR_FILENO) != 0; }
void note_stdin_terminal(const char* verb) {
  if (::isatty(STDIN_FILENO))
    std::fprintf(stderr,
                 "%s: reading the log from standard input, a terminal: paste it and end with "
                 "Ctrl-D, or pipe a file (%s ... - < log.csv)\n",
                 verb, verb);
}
std::vector<std::string> split_commas(const std::string& s) {
  std::vector<std::string> v;
  std::size_t p = 0;
  while (true) {
    const std::size_t q = s.find(',', p);
    v.push_back(s.substr(p, q == std::string::npos ? std::string::npos : q - p));
    if (q == std::string::npos) return v;
    p = q + 1;
  }
}

RegressorExtras extras_option(const std::string& text, bool allow_auto) {
  if (text.find_first_not_of(" ,") == std::string::npos)
    throw InputError("--extras: '" + text + "' names no extra (an unset shell variable?): give " +
                     (allow_auto ? "auto (the default), none," : "none (the default),") +
                     " or a list such as coulomb,armature");
  if (text == "none" || (allow_auto && text == "auto")) return {};
  const std::vector<std::string> names = split_commas(text);
  for (const char* alone : {"auto", "none"})
    if ((allow_auto || std::string(alone) == "none") &&
        std::find(names.begin(), names.end(), alone) != names.end())
      throw InputError(std::string("--extras: '") + alone +
                       "' stands alone: give it without other extras");
  return parse_extras(names, "--extras");
}

namespace {

std::vector<std::string>& missing_inputs() {
  static std::vector<std::string> v;
  return v;
}

/// Edit distance (insertions, deletions, substitutions) for "did you mean".
std::size_t distance(const std::string& a, const std::string& b) {
  std::vector<std::size_t> row(b.size() + 1);
  for (std::size_t j = 0; j <= b.size(); ++j) row[j] = j;
  for (std::size_t i = 1; i <= a.size(); ++i) {
    std::size_t diag = row[0];
    row[0] = i;
    for (std::size_t j = 1; j <= b.size(); ++j) {
      const std::size_t up = row[j];
      row[j] = std::min({row[j] + 1, row[j - 1] + 1, diag + (a[i - 1] == b[j - 1] ? 0 : 1)});
      diag = up;
    }
  }
  return row[b.size()];
}

/// The name in `names` closest to `word` by edit distance, and the distance.
std::pair<std::string, std::size_t> closest_name(const std::string& word,
                                                 const std::vector<std::string>& names) {
  std::pair<std::string, std::size_t> best{"", std::string::npos};
  for (const std::string& n : names)
    if (const std::size_t d = distance(word, n); d < best.second) best = {n, d};
  return best;
}

/// "a, b, c".
std::string joined(const std::vector<std::string>& names) {
  std::string all;
  for (const std::string& n : names) all += (all.empty() ? "" : ", ") + n;
  return all;
}

}  // namespace

CLI::Validator existing_input(bool allow_stdin) {
  return CLI::Validator(
      [allow_stdin](std::string& path) -> std::string {
        if (allow_stdin && path == "-") return {};
        struct stat st {};
        if (path.empty())
          missing_inputs().push_back("'' (an empty path: an unset shell variable?): give a file");
        else if (path == "-")
          missing_inputs().push_back(
              "-: standard input is not read here (only the logs of observe, identify and "
              "predict are): give a file");
        else if (::stat(path.c_str(), &st) != 0)
          missing_inputs().push_back(path + ": no such file");
        else if (S_ISDIR(st.st_mode))
          missing_inputs().push_back(path + ": is a directory, not a file");
        return {};  // reported together once parsing is done
      },
      "FILE");
}

CLI::Validator output_path(const std::string& label) {
  return CLI::Validator(
      [](std::string& path) -> std::string {
        return path.empty() ? "the path is empty (an unset shell variable?): give a name" : "";
      },
      label);
}

CLI::Validator filter_stages_rule() {
  return CLI::Validator(
      [](std::string& value) -> std::string {
        int stages = 0;
        const char* end = value.data() + value.size();
        const auto [ptr, ec] = std::from_chars(value.data(), end, stages);
        if (ec != std::errc{} || ptr != end || !valid_filter_stages(stages))
          return "'" + value + "' " + kFilterStagesRule;
        return {};
      },
      "{1,2}");
}

namespace {

/// `text` without one leading '+', as [begin, end) for std::from_chars.
std::pair<const char*, const char*> unsigned_text(const std::string& text) {
  const char* begin = text.data();
  const char* end = begin + text.size();
  if (begin != end && *begin == '+') {
    ++begin;
    if (begin != end && *begin == '-') return {end, end};  // "+-5" is no number
  }
  return {begin, end};
}

/// Empty when `text` is a finite double (stored in v), else the reason.
std::string finite_reason(const std::string& text, double& v) {
  const auto [begin, end] = unsigned_text(text);
  const auto [ptr, ec] = std::from_chars(begin, end, v);
  if (ec == std::errc::result_out_of_range) return "'" + text + "' is out of a double's range";
  if (ec != std::errc{} || ptr != end || begin == end) return "'" + text + "' is not a number";
  if (!std::isfinite(v)) return "'" + text + "' is not a finite number";
  return {};
}

/// A finite number above 0 (strict) or at least 0, labelled `label`.
CLI::Validator finite_from_zero(bool strict, const char* label) {
  return CLI::Validator(
      [strict](std::string& value) {
        double v = 0;
        std::string why = finite_reason(value, v);
        if (why.empty() && !(strict ? v > 0 : v >= 0))
          why = "'" + value + (strict ? "' must be > 0" : "' must be >= 0");
        return why;
      },
      label);
}

}  // namespace

std::string read_text(const std::string& path) {
  try {
    return read_input_file(path, SIZE_MAX);  // hosmo's own files (a history may be long)
  } catch (const InputError&) {
    return "";
  }
}

CLI::Validator finite_number() {
  return CLI::Validator(
      [](std::string& value) {
        double v = 0;
        return finite_reason(value, v);
      },
      "");
}

namespace {
/// Empty when `value` is a whole number in a long long's range (stored in
/// v, and `value` rewritten in canonical decimal for CLI11, whose own
/// conversion reads "010" as octal 8), else the reason.
std::string whole_reason(std::string& value, long long& v) {
  const NumberError e = parse_integer(value, v);
  if (e == NumberError::out_of_range)
    return "'" + value + "' is past the range of a whole number (|x| < 9.2e18)";
  if (e != NumberError::none) return "'" + value + "' is not a whole number";
  value = std::to_string(v);
  return {};
}
}  // namespace

CLI::Validator whole_number() {
  return CLI::Validator(
      [](std::string& value) {
        long long v = 0;
        return whole_reason(value, v);
      },
      "");
}

CLI::Validator whole_number_in(long long lo, long long hi) {
  const std::string range = "[" + std::to_string(lo) + ", " + std::to_string(hi) + "]";
  return CLI::Validator(
      [range, lo, hi](std::string& value) {
        const std::string given = value;
        long long v = 0;
        std::string why = whole_reason(value, v);
        if (why.empty() && !(v >= lo && v <= hi)) why = "'" + given + "' is outside " + range;
        return why;
      },
      "in " + range);
}

CLI::Validator number_in(double lo, double hi) {
  char label[64];
  std::snprintf(label, sizeof label, "in [%g, %g]", lo, hi);
  return CLI::Validator(
      [lo, hi](std::string& value) {
        double v = 0;
        std::string why = finite_reason(value, v);
        if (why.empty() && !(v >= lo && v <= hi)) {
          char range[96];
          std::snprintf(range, sizeof range, "' is outside [%g, %g]", lo, hi);
          why = "'" + value + range;
        }
        return why;
      },
      label);
}

CLI::Validator positive_number() { return finite_from_zero(true, "POSITIVE"); }

CLI::Validator non_negative_number() { return finite_from_zero(false, "NONNEGATIVE"); }

}  // namespace hosmo::cli

namespace hosmo::cli {

namespace {

/// CLI11's parse error in hosmo's words, with what most likely caused it:
/// a single option given twice, an option without its value, a file more
/// than the verb takes, and files or values swallowed by an option of
/// several values (--validate A LOG, --position-noise V LOG).
std::string explain_parse_error(const CLI::ParseError& e, const CLI::App& given,
                                const std::string& verb) {
  std::string what = e.what();
  const std::string twice = ": At Most 1 required but received ";
  if (const auto at = what.find(twice); at != std::string::npos)
    what =
        what.substr(0, at) + ": given " + what.substr(at + twice.size()) + " times; give it once";
  const std::string lacks = ": 1 required ";
  if (const auto at = what.find(lacks); at != std::string::npos &&
                                        what.size() > at + lacks.size() + 8 &&
                                        what.compare(what.size() - 8, 8, " missing") == 0)
    what = what.substr(0, at) + ": its value is missing (" +
           what.substr(at + lacks.size(), what.size() - 8 - at - lacks.size()) + ")";
  // The verb's files (identify's logs, observe's log): one positional each.
  const CLI::Option* files = nullptr;
  for (const CLI::Option* opt : given.get_options())
    if (!files && opt->get_positional()) files = opt;
  const std::string positional = files ? files->get_name() : "";
  const bool missing = files && files->get_required() && files->count() == 0;
  if (dynamic_cast<const CLI::ExtrasError*>(&e) && files && files->get_items_expected_max() == 1)
    return what + " (" + verb + " takes one " + positional + ": run it once per " + positional +
           ")";
  if (dynamic_cast<const CLI::RequiredError*>(&e) && missing)
    for (const CLI::Option* opt : given.get_options())
      if (!opt->get_positional() && opt->get_items_expected_max() > 1 && opt->count() >= 2)
        return what + ": the " + std::to_string(opt->count()) + " files after " + opt->get_name() +
               " were all taken as its values (it takes every file that follows it); give the " +
               positional + " before " + opt->get_name() + ", or end its list with '--'";
  if (!positional.empty() && (dynamic_cast<const CLI::ValidationError*>(&e) ||
                              dynamic_cast<const CLI::ConversionError*>(&e)))
    for (const CLI::Option* opt : given.get_options()) {
      if (opt->get_positional() || opt->get_items_expected_max() <= 1 ||
          opt->get_type_name().find("FILE") != std::string::npos)
        continue;
      for (const std::string& v : opt->results()) {
        struct stat st {};
        if (::stat(v.c_str(), &st) == 0 && S_ISREG(st.st_mode))
          return what + " ('" + v + "' is a file, taken as one more value of " + opt->get_name() +
                 ", which takes every value that follows it: give the " + positional + " before " +
                 opt->get_name() + ", or end its list with '--')";
      }
    }
  return what;
}

}  // namespace

int run_main(int argc, char** argv) {
  missing_inputs().clear();
  CLI::App app{
      "hosmo: actuator fault diagnosis of robot manipulators with higher-order sliding-mode "
      "observers.\nStages: identify (model.yaml) -> tune/export (observer.yaml) -> observe.\n"
      "Run 'hosmo VERB --help' for a verb's options and an example.",
      "hosmo"};
  // The numerics line: what decides the last bits of every output on this
  // machine (tests/data/numerics.txt holds the bundled files' own).
  app.set_version_flag("--version", [] {
    return std::string("hosmo ") + HOSMO_VERSION + ", " + mpi_build_info() +
           "\nnumerics: " + numerics_fingerprint();
  });
  app.require_subcommand(1);
  Action action;
  add_simulate(app, action);
  add_identify(app, action);
  add_predict(app, action);
  add_excite(app, action);
  add_tune(app, action);
  add_campaign(app, action);
  add_export(app, action);
  add_observe(app, action);
  add_evaluate(app, action);
  add_report(app, action);
  install_cleanup_handlers();
  // An unknown verb: name it and the closest real one.
  std::vector<std::string> verbs;
  for (const CLI::App* s : app.get_subcommands({})) verbs.push_back(s->get_name());
  if (argc >= 2 && argv[1][0] != '-') {
    const std::string verb = argv[1];
    const auto [closest, best] = closest_name(verb, verbs);
    if (best != 0) {
      std::cerr << "hosmo: error: unknown verb '" << verb << "'";
      if (best <= std::max<std::size_t>(2, verb.size() / 2))
        std::cerr << "; did you mean '" << closest << "'?";
      else
        std::cerr << "; the closest verb is '" << closest << "'";
      std::cerr << "\nverbs: " << joined(verbs) << " (hosmo --help)\n";
      return 2;
    }
  }
  try {
    app.parse(argc, argv);
  } catch (const CLI::CallForHelp& e) {
    return app.exit(e);
  } catch (const CLI::CallForAllHelp& e) {
    return app.exit(e);
  } catch (const CLI::CallForVersion& e) {
    return app.exit(e);
  } catch (const CLI::ParseError& e) {
    // One voice: hosmo's error prefix, the verb, CLI11's rule, and where to look.
    std::string verb;
    const CLI::App* given = nullptr;
    for (const CLI::App* s : app.get_subcommands()) verb = s->get_name(), given = s;
    if (!given) {
      std::cerr << "hosmo: error: give a verb: " << joined(verbs) << " (hosmo --help)\n";
      return 2;
    }
    // A misspelt long option first: CLI11 would report a required option
    // as missing, or list it among the unexpected arguments.
    // An unknown short option (a letter after one '-'; "-1" and "-inf" are numbers) is
    // named with the verb's short options.
    std::vector<std::string> names, shorts;
    for (const CLI::Option* opt : given->get_options()) {
      for (const std::string& l : opt->get_lnames()) names.push_back("--" + l);
      for (const std::string& l : opt->get_snames()) shorts.push_back("-" + l);
    }
    for (int k = 2; k < argc; ++k) {
      std::string arg = argv[k];
      if (arg == "--") break;
      double value = 0;  // "-inf", "-nan" are values, not options (a NaN is still a number)
      const NumberError read = parse_number(arg, value);
      const bool number = read != NumberError::not_a_number && read != NumberError::empty;
      if (!number && arg.size() >= 2 && arg[0] == '-' && arg[1] != '-' &&
          std::isalpha(static_cast<unsigned char>(arg[1]))) {
        const std::string letter = arg.substr(0, 2);
        if (std::find(shorts.begin(), shorts.end(), letter) != shorts.end()) continue;
        std::cerr << "hosmo: error: " << verb << ": unknown option '" << letter << "'";
        std::cerr << "; the short options of '" << verb << "' are " << joined(shorts)
                  << " (the others are long: --name)";
        std::cerr << "\nrun 'hosmo " << verb << " --help' for the options\n";
        return 2;
      }
      if (arg.rfind("--", 0) != 0 || arg.size() == 2) continue;
      arg = arg.substr(0, arg.find('='));
      const auto [closest, best] = closest_name(arg, names);
      if (best == 0) continue;
      std::cerr << "hosmo: error: " << verb << ": unknown option '" << arg << "'";
      if (best <= std::max<std::size_t>(2, arg.size() / 3))
        std::cerr << "; did you mean '" << closest << "'?";
      std::cerr << "\nrun 'hosmo " << verb << " --help' for the options\n";
      return 2;
    }
    std::cerr << "hosmo: error: " << verb << ": " << explain_parse_error(e, *given, verb);
    std::cerr << "\nrun 'hosmo " << verb << " --help' for the options\n";
    return 2;
  }
  if (!missing_inputs().empty()) {
    std::cerr << "hosmo: error: " << missing_inputs().size() << " input file(s) missing:\n";
    for (const auto& m : missing_inputs()) std::cerr << "  " << m << "\n";
    return 2;
  }
  // Under MPI every rank meets the same error (Communicator::check): rank 0
  // alone reports it, and every rank finalizes MPI before it exits.
  int rc = 2;
  try {
    rc = action ? action() : 2;
  } catch (const hosmo::InputError& e) {
    if (!secondary_rank()) std::cerr << "hosmo: error: " << e.what() << "\n";
    rc = 2;
  } catch (const std::exception& e) {
    if (!secondary_rank()) std::cerr << "hosmo: failure: " << e.what() << "\n";
    rc = 1;
  }
  finalize_world();
  return rc;
}

}  // namespace hosmo::cli
