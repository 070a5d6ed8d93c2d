// talus — command-line front end: run a scene, compare variants of it, list modules, print module parameters.
#include <unistd.h>
#if defined(__GLIBC__)
#include <malloc.h>
#endif

#include <algorithm>
#include <boost/program_options.hpp>
#include <cctype>
#include <cmath>
#include <cstdio>
#include <fstream>
#include <initializer_list>
#include <nlohmann/json.hpp>
#include <cstdlib>
#include <iostream>
#include <limits>
#include <memory>
#include <set>
#include <sstream>

#include "compare.hpp"
#include "run_report.hpp"

#include "talus/boundary.hpp"
#include "talus/input.hpp"
#include "talus/kernel.hpp"
#include "talus/loader.hpp"
#include "talus/plugin.hpp"
#include "talus/pressure_solver.hpp"
#include "talus/rheology.hpp"
#include "talus/scene.hpp"
#include "talus/simulation.hpp"

namespace po = boost::program_options;
namespace fs = std::filesystem;

namespace talus::app {


void load_modules(const SceneInput& input, PluginLoader& loader, Registry& registry, bool* all_loaded) {
  for (const auto& p : input.plugins()) loader.load(p, input.directory());
  // A module not registered by a listed plug-in is looked up in <type>.so on the plug-in path.
  for (const auto& [block, family, fallback] : module_blocks()) {
    const std::string type = input.type_of(block, fallback);
    if (!registry.try_find(family, type) && !loader.resolve(type).empty()) loader.load(type);
    if (!registry.try_find(family, type) && !*all_loaded) {
      // unknown name: load every plug-in on the path so the error lists every known name with its file
      std::vector<std::string> ignored;
      loader.load_all(&ignored);
      *all_loaded = true;
    }
    if (!registry.try_find(family, type)) {
      // the registry's message lists every known name; it is prefixed with where the name is given (file:line, or
      // the --set override), unless the block is left out and its default is missing
      const std::string at = input.type_location(block);
      try {
        (void)registry.find(family, type);
      } catch (const InputError& e) {
        if (at.empty()) throw;
        throw InputError(at + ": " + block + ".type: " + e.what());
      }
    }
  }
}

std::vector<std::shared_ptr<void>> make_environments(const std::vector<const SceneInput*>& inputs,
                                                     const Registry& registry, int& argc, char**& argv) {
  std::set<std::string> used;
  for (const SceneInput* input : inputs)
    for (const auto& [block, family, fallback] : module_blocks())
      if (const RegistryEntry* e = registry.try_find(family, input->type_of(block, fallback))) used.insert(e->plugin);
  std::vector<std::shared_ptr<void>> environments;
  for (std::size_t i = 0; i < registry.environments().size(); ++i)
    if (used.count(registry.environment_plugin(i))) environments.push_back(registry.environments()[i].second(argc, argv));
  return environments;
}

void print_warnings(const PluginLoader& loader) {
  for (const auto& w : loader.warnings()) std::cerr << "warning: " << w << "\n";
}

}  // namespace talus::app

namespace {

const char* kUsage = R"(talus — incompressible SPH for dry granular flows (He & Liang ISPH method)

Usage:
  talus run SCENE.yaml [--set key=value]... [--output DIR] [--overwrite] [--plain] [--quiet]
  talus run --resume DIR     continue an interrupted run from its checkpoint, into the same folder
  talus compare SCENE.yaml --variant NAME:key=value[,key=value...]... [--variants FILE.yaml]
                [--set key=value]... [--output DIR] [--jobs N] [--overwrite]
                             run variants of a scene side by side and tabulate their results (below)
  talus list                 every available module by family, with the file it comes from
  talus params NAME          a module's parameters as an annotated YAML block (NAME or FAMILY/NAME; the
                             framework's own blocks too: sph, time, output, projection, stress)
  talus params --all [--markdown]
                             every framework block and every module of every family, as YAML or as Markdown
                             tables (docs/parameters.md is `talus params --all --markdown > docs/parameters.md`)
  talus COMMAND --help       the usage of one command
  talus --version
  talus --help

Plug-ins are looked up in $TALUS_PLUGIN_PATH and in the plug-in directory beside the executable; a scene
may list more under `plugins: [name, /path/to/my_law.so]`. A folder of $TALUS_PLUGIN_PATH that does not exist,
is no folder or cannot be read is skipped with a warning. Results go to results/<scene name>/ unless --output
is given; an existing result directory is never overwritten without --overwrite.

Exit status:
  0  done: the run finished or completed (talus compare: every variant ran)
  2  input error: a bad scene file, --set override or command line; nothing was run or written
  3  a run failed (talus compare: a variant failed); its summary.json says why
  4  any other error, e.g. a file or folder that cannot be read or written
  5  talus run was interrupted (SIGINT or SIGTERM) and stopped; its summary.json has status interrupted
talus list and talus params --all exit with 1 when a plug-in on the path cannot be loaded (each is named).
)";

const char* kRunUsage = R"(talus run SCENE.yaml [--set key=value]... [--output DIR] [--overwrite] [--plain] [--quiet]
  Runs the scene. --set overrides a key of the scene file: dotted keys (--set scene.column.height=0.4; a key of
  the scene block may leave out `scene.`), values as YAML (--set scene.release_schedule=[1, 2],
  --set rheology={type: mu_i}); an error in an override names it (command line (--set ...)). Results go to DIR
  (--output, -o; default results/<scene name>/): summary.json, diagnostics.csv, frames/particles.pvd and the
  scene as run (scene.yaml); an existing result folder is replaced only with --overwrite, and then only the files
  an earlier Talus run listed in its talus_run.json. A checkpoint (checkpoint.bin) is written every
  output.checkpoint_interval / checkpoint_wall_interval and at every stop but a failure.
talus run --resume DIR
  Continues the run in DIR from its checkpoint, into DIR: the same scene and modules, bit for bit the result of an
  uninterrupted run; its frames, diagnostics.csv and pvd continue as one series.
  --plain      log lines instead of a progress bar (the default when stderr is not a terminal)
  --quiet, -q  no progress output
  --help, -h   this text
  Exit status:
    0  the run finished or completed (also not_at_rest: its results are not final, summary.json says why)
    2  input error (bad scene file, --set override or option); nothing was run or written
    3  the run failed; summary.json says why
    4  any other error, e.g. a file or folder that cannot be read or written
    5  the run was interrupted (SIGINT or SIGTERM) and stopped; summary.json has status interrupted
)";

const char* kListUsage = R"(talus list
  Every available module by family, with the plug-in file it comes from, after the plug-in search path
  ($TALUS_PLUGIN_PATH, then the plug-in directory beside the executable). A folder of the path that does not
  exist, is no folder or cannot be read is skipped with a warning. Exit status 0, or 1 when a plug-in on the
  path cannot be loaded (each is named in a warning).
)";

const char* kParamsUsage = R"(talus params NAME
  A module's parameters as an annotated YAML block: NAME or FAMILY/NAME (rheology/mu_i), or one of the
  framework's own blocks (sph, time, output, projection, stress). Exit status 0, 2 when there is no such module.
talus params --all [--markdown]
  Every framework block and every module of every family, as YAML or as Markdown tables (docs/parameters.md is
  `talus params --all --markdown > docs/parameters.md`). Exit status 0, or 1 when a plug-in on the path cannot
  be loaded (each is named in a warning).
)";

using talus::module_blocks;

int cmd_list(const std::vector<std::string>& args) {
  if (!args.empty()) {
    if (args.front() == "--help" || args.front() == "-h") {
      std::cout << kListUsage;
      return 0;
    }
    std::cerr << "talus list: unexpected argument '" << args.front() << "'; the command takes none\n\n" << kListUsage;
    return 2;
  }
  talus::Registry registry;
  talus::PluginLoader loader(registry);
  talus::app::print_warnings(loader);
  std::vector<std::string> errors;
  loader.load_all(&errors);
  std::cout << "Plug-in search path:\n";
  for (const auto& d : loader.search_path()) std::cout << "  " << d.string() << "\n";
  for (const auto& fam : registry.families()) {
    std::cout << "\n" << fam << ":\n";
    for (const auto* e : registry.entries(fam))
      std::cout << "  " << e->name << std::string(e->name.size() < 24 ? 24 - e->name.size() : 1, ' ') << e->doc
                << "\n  " << std::string(24, ' ') << "(" << e->plugin << " " << e->version << ", " << e->source
                << ")\n";
  }
  for (const auto& e : errors) std::cerr << "warning: " << e << "\n";
  return errors.empty() ? 0 : 1;
}

int cmd_params(const std::string& what) {
  talus::Registry registry;
  talus::PluginLoader loader(registry);
  talus::app::print_warnings(loader);
  std::string family, name = what;
  if (auto slash = what.find('/'); slash != std::string::npos) family = what.substr(0, slash), name = what.substr(slash + 1);
  const auto framework = talus::framework_blocks();
  if (family.empty() || family == "framework")
    for (const auto& [block, decl] : framework)
      if (block == name) {
        std::cout << talus::declaration_yaml(block, "(framework)", "framework block", decl);
        return 0;
      }
  try {
    loader.load(name);
  } catch (const talus::InputError&) {
    std::vector<std::string> errors;
    loader.load_all(&errors);
  }
  std::vector<const talus::RegistryEntry*> found;
  for (const auto& fam : registry.families())
    if (family.empty() || fam == family)
      if (const auto* e = registry.try_find(fam, name)) found.push_back(e);
  if (found.empty()) {
    std::cerr << "talus params: no module named '" << what << "'. Known modules:\n";
    for (const auto& fam : registry.families())
      for (const auto* e : registry.entries(fam)) std::cerr << "  " << fam << "/" << e->name << "\n";
    std::cerr << "and the framework's blocks:\n";
    for (const auto& [block, decl] : framework) std::cerr << "  framework/" << block << "\n";
    return 2;
  }
  for (const auto* e : found) {
    std::string block = e->family;
    talus::ParamDecl d;
    e->declare(d);
    std::cout << talus::declaration_yaml(block, e->name, e->doc + " [" + e->source + "]", d) << "\n";
  }
  return 0;
}

// ------------------------------------------------------------------------------------- talus params --all
std::string type_word(const talus::ParamSpec& s) {
  switch (s.type) {
    case talus::ParamType::real: return "real";
    case talus::ParamType::integer: return "integer";
    case talus::ParamType::boolean: return "boolean";
    case talus::ParamType::string: return "string";
    case talus::ParamType::choice: return "choice";
    case talus::ParamType::reals: return "list of reals";
    case talus::ParamType::table: return "table";
    case talus::ParamType::section: return "block";
  }
  return "?";
}

/// "[0, 1]", "(0, inf)" for a bounded real or integer key, "" for an unbounded one.
std::string range_words(const talus::ParamSpec& s) {
  const bool lo = std::isfinite(s.min), hi = std::isfinite(s.max);
  if (!lo && !hi) return "";
  auto bound = [&](double v) {
    char buf[40];
    if (s.type == talus::ParamType::integer) std::snprintf(buf, sizeof buf, "%.0f", v);
    else std::snprintf(buf, sizeof buf, "%.12g", v);
    return std::string(buf);
  };
  return std::string(lo && !s.min_open ? "[" : "(") + (lo ? bound(s.min) : "-inf") + ", " +
         (hi ? bound(s.max) : "inf") + (hi && !s.max_open ? "]" : ")");
}

/// A Markdown table cell: no line breaks, '|' escaped.
std::string cell(const std::string& text) {
  std::string out;
  for (char c : text) {
    if (c == '|') out += "\\|";
    else if (c == '\n' || c == '\r') out += ' ';
    else out += c;
  }
  return out;
}

void markdown_rows(std::ostream& o, const talus::ParamDeclData& d, const std::string& prefix) {
  for (const auto& s : d.specs) {
    const std::string key = prefix + s.name;
    std::string def, range = range_words(s);
    if (s.type == talus::ParamType::section) def = "";
    else if (s.required) def = "required";
    else if (const auto* str = std::get_if<std::string>(&s.default_value); str && str->empty()) def = "`\"\"`";
    else def = "`" + cell(talus::to_yaml(s.default_value)) + "`";
    if (s.type == talus::ParamType::choice) {
      range.clear();
      for (const auto& c : s.choices) range += (range.empty() ? "" : ", ") + ("`" + c + "`");
    }
    const std::string unit = s.unit == "-" || s.unit.empty() ? (s.type == talus::ParamType::real ? "-" : "") : s.unit;
    o << "| `" << key << "` | " << type_word(s) << " | " << def << " | " << cell(unit) << " | " << range << " | "
      << cell(s.doc) << " |\n";
    if (s.type == talus::ParamType::section) markdown_rows(o, *s.section, key + ".");
  }
}

void markdown_table(std::ostream& o, const talus::ParamDecl& decl) {
  if (decl.specs().empty()) {
    o << "No parameters besides `type`.\n\n";
    return;
  }
  o << "| key | type | default | unit | range / choices | description |\n|---|---|---|---|---|---|\n";
  markdown_rows(o, *decl.data(), "");
  o << "\n";
}

/// GitHub's heading anchor: lower case, punctuation other than '-' and '_' dropped, spaces to '-'.
std::string anchor(const std::string& heading) {
  std::string a;
  for (char c : heading) {
    if (std::isalnum(static_cast<unsigned char>(c)) || c == '_' || c == '-') a += static_cast<char>(std::tolower(c));
    else if (c == ' ') a += '-';
  }
  return a;
}

/// Every framework block and every module of every family found on the plug-in path, as YAML or Markdown.
int cmd_params_all(bool markdown) {
  talus::Registry registry;
  talus::PluginLoader loader(registry);
  talus::app::print_warnings(loader);
  std::vector<std::string> errors;
  loader.load_all(&errors);
  for (const auto& e : errors) std::cerr << "warning: " << e << "\n";
  // families in scene-file order (module_blocks), then any other family a plug-in registered
  std::vector<std::pair<std::string, std::string>> families;  // (family, block)
  for (const auto& [block, family, fallback] : module_blocks()) families.emplace_back(family, block);
  for (const auto& fam : registry.families())
    if (std::none_of(families.begin(), families.end(), [&](const auto& f) { return f.first == fam; }))
      families.emplace_back(fam, fam);
  const auto framework = talus::framework_blocks();
  if (!markdown) {
    for (const auto& [block, decl] : framework)
      std::cout << talus::declaration_yaml(block, "(framework)", "framework block", decl) << "\n";
    for (const auto& [fam, block] : families)
      for (const auto* e : registry.entries(fam)) {
        talus::ParamDecl d;
        e->declare(d);
        std::cout << talus::declaration_yaml(block, e->name, e->doc + " [" + e->plugin + " " + e->version + "]", d)
                  << "\n";
      }
    return errors.empty() ? 0 : 1;
  }
  std::ostringstream o;
  o << "# Parameters\n\n"
    << "Generated from the parameter declarations (talus " << TALUS_VERSION_STRING << ", the plug-ins of the build "
    << "tree) by\n`build/bin/talus params --all --markdown > docs/parameters.md`; do not edit it by hand: change a "
       "module's\n`declare(ParamDecl&)` and rerun the command.\n\n"
    << "A scene file is a map of blocks. The framework's blocks (`sph`, `time`, ...) are always there, with the "
       "defaults\nbelow; a module block (`rheology: {type: mu_i, ...}`) selects a module of its family by `type:` "
       "and takes that\nmodule's keys. Keys of a nested block are written with dots (`column.height`), as in "
       "`--set scene.column.height=0.2`.\n`talus params NAME` prints one block as annotated YAML.\n\n"
    << "- Framework blocks:";
  for (std::size_t k = 0; k < framework.size(); ++k)
    o << (k ? "," : "") << " [`" << framework[k].first << "`](#" << anchor(framework[k].first) << ")";
  o << "\n";
  for (const auto& [fam, block] : families) {
    const auto entries = registry.entries(fam);
    if (entries.empty()) continue;
    o << "- `" << block << ":` modules:";
    for (std::size_t k = 0; k < entries.size(); ++k)
      o << (k ? "," : "") << " [`" << entries[k]->name << "`](#" << anchor(block + ": " + entries[k]->name) << ")";
    o << "\n";
  }
  o << "\n## Framework blocks\n\n";
  for (const auto& [block, decl] : framework) {
    o << "### " << block << "\n\n";
    markdown_table(o, decl);
  }
  for (const auto& [fam, block] : families) {
    const auto entries = registry.entries(fam);
    if (entries.empty()) continue;
    std::string fallback;
    for (const auto& [b, f, def] : module_blocks())
      if (b == block) fallback = def;
    o << "## Block `" << block << ":` (" << fam << " modules" << (fallback.empty() ? ", `type:` required" : "")
      << (fallback.empty() ? "" : ", default `type: " + fallback + "`") << ")\n\n";
    for (const auto* e : entries) {
      talus::ParamDecl d;
      e->declare(d);
      o << "### " << block << ": " << e->name << "\n\n"
        << cell(e->doc) << " (plug-in `" << e->plugin << "` " << e->version << ")\n\n";
      markdown_table(o, d);
    }
  }
  std::string text = o.str();
  while (text.size() > 1 && text[text.size() - 1] == '\n' && text[text.size() - 2] == '\n') text.pop_back();
  std::cout << text;
  return errors.empty() ? 0 : 1;
}

/// The first of these environment variables that holds a non-negative integer, else `fallback`.
long env_integer(std::initializer_list<const char*> vars, long fallback) {
  for (const char* var : vars)
    if (const char* v = std::getenv(var)) {
      char* end = nullptr;
      const long n = std::strtol(v, &end, 10);
      if (end != v && n >= 0) return n;
    }
  return fallback;
}
/// The number of processes of the MPI job this process was started in and its rank (1 and 0 without a launcher):
/// Open MPI's mpirun sets OMPI_COMM_WORLD_SIZE/_RANK, MPICH's and Slurm's PMI launchers PMI_SIZE/_RANK.
long mpi_job_size() { return std::max(1L, env_integer({"OMPI_COMM_WORLD_SIZE", "PMI_SIZE", "PMIX_SIZE"}, 1)); }
long mpi_job_rank() { return env_integer({"OMPI_COMM_WORLD_RANK", "PMI_RANK", "PMIX_RANK"}, 0); }

int cmd_run(int argc, char** argv, const std::vector<std::string>& args) {
  const long job_size = mpi_job_size();
  po::options_description opts("talus run options");
  std::vector<std::string> sets;
  std::string output, scene_file, resume;
  opts.add_options()("set", po::value(&sets)->composing(), "override a scene key: --set a.b.c=value")(
      "resume", po::value(&resume), "continue the run in DIR from its checkpoint, into the same folder")(
      "output,o", po::value(&output), "result directory (default results/<scene name>)")(
      "overwrite", "replace an existing result directory")("plain", "log lines instead of a progress bar")(
      "quiet,q", "no progress output")("help,h", "this text")("scene", po::value(&scene_file), "scene file");
  po::positional_options_description pos;
  pos.add("scene", 1);
  po::variables_map vm;
  try {
    po::store(po::command_line_parser(args).options(opts).positional(pos).run(), vm);
    po::notify(vm);
  } catch (const po::error& e) {
    std::cerr << "talus run: " << e.what() << "\n\n" << kRunUsage;
    return 2;
  }
  if (vm.count("help")) {
    std::cout << kRunUsage;
    return 0;
  }
  if (!resume.empty()) {
    if (!scene_file.empty() || !sets.empty() || !output.empty() || vm.count("overwrite")) {
      std::cerr << "talus run --resume DIR continues a run as it began, into DIR: give no scene file, --set, "
                   "--output or --overwrite with it\n";
      return 2;
    }
    scene_file = (fs::path(resume) / "scene.yaml").string();
    output = resume;
    if (!fs::exists(scene_file)) {
      std::cerr << "talus run --resume: " << scene_file << " does not exist; " << resume
                << " is not the folder of a Talus run\n";
      return 2;
    }
  }
  if (scene_file.empty()) {
    std::cerr << "talus run: no scene file given\n\n" << kRunUsage;
    return 2;
  }
  // started by mpirun with several processes: one simulation over all of them (distribution tpetra unless the scene
  // names another); only rank 0 talks
  if (job_size > 1) {
    const talus::SceneInput probe = talus::SceneInput::load(scene_file, sets);
    if (probe.type_of("distribution", "serial") == "serial") sets.push_back("distribution.type=tpetra");
    if (mpi_job_rank() != 0) vm.insert({"quiet", po::variable_value()});
  }
  const bool speaks = mpi_job_rank() == 0;
  talus::SceneInput input = talus::SceneInput::load(scene_file, sets);
  talus::Registry registry;
  talus::PluginLoader loader(registry);
  talus::app::print_warnings(loader);
  bool all_loaded = false;
  talus::app::load_modules(input, loader, registry, &all_loaded);
  // Run environments (e.g. Tpetra::ScopeGuard) outlive every module: created first, destroyed last.
  std::vector<std::shared_ptr<void>> environments = talus::app::make_environments({&input}, registry, argc, argv);
  talus::RunOutcome outcome;
  {
    talus::RunOptions options;
    options.output_dir = output;
    options.overwrite = vm.count("overwrite") != 0;
    options.plain_progress = vm.count("plain") != 0 || !isatty(2);
    options.quiet = vm.count("quiet") != 0;
    options.resume = !resume.empty();
    talus::Simulation sim(input, registry, options);
    outcome = sim.run();
  }
  if (speaks) {
    if (fs::exists(outcome.output_dir / "summary.json")) talus::app::print_results(outcome.output_dir / "summary.json");
    std::cout << "talus: " << outcome.status << " — " << outcome.reason << "\n";
    for (const auto& w : outcome.warnings) std::cout << "talus: warning: " << w << "\n";
    std::string written;  // only the files that are there
    for (const char* f : {"summary.json", "diagnostics.csv", "frames/particles.pvd"})
      if (fs::exists(outcome.output_dir / f)) written += (written.empty() ? "" : ", ") + std::string(f);
    std::cout << "results in " << outcome.output_dir.string() << " ("
              << (written.empty() ? "nothing written" : written) << ")\n";
  }
  while (!environments.empty()) environments.pop_back();
  return outcome.status == "failed" ? 3 : outcome.status == "interrupted" ? 5 : 0;
}

/// A std::filesystem error as a sentence naming the operation and the path(s), e.g. "cannot create the folder
/// results/x/frames: Permission denied" (its own text reads "filesystem error: cannot create directories:
/// Permission denied [results/x/frames]").
std::string describe(const fs::filesystem_error& e) {
  std::string op = e.what();
  const std::string prefix = "filesystem error: ", reason = e.code().message();
  if (op.rfind(prefix, 0) == 0) op = op.substr(prefix.size());
  if (const auto at = op.find(": " + reason); at != std::string::npos) op = op.substr(0, at);
  else if (const auto bracket = op.find(" ["); bracket != std::string::npos) op = op.substr(0, bracket);
  const auto has = [&](const char* word) { return op.find(word) != std::string::npos; };
  std::string verb;
  if (has("create")) verb = "cannot create the folder";
  else if (has("remove")) verb = "cannot remove";
  else if (has("rename")) verb = "cannot rename";
  else if (has("copy")) verb = "cannot copy";
  else if (has("iterator")) verb = "cannot list the folder";
  else if (has("permissions")) verb = "cannot change the permissions of";
  else if (has("space")) verb = "cannot find the free space of";
  else if (has("current path")) verb = "cannot use the working folder";
  else if (has("symlink")) verb = "cannot read the link";
  else verb = "cannot access";
  std::string text = verb;
  if (!e.path1().empty()) text += " " + e.path1().string();
  if (!e.path2().empty()) text += " to " + e.path2().string();
  return text + ": " + reason + (verb == "cannot access" && !op.empty() ? " (" + op + ")" : "");
}

/// Large blocks (pair lists, matrices, the neighbour search's buffers: megabytes per step at 10^5 particles) come from
/// the heap and stay there when freed. glibc's default maps every block above its mmap threshold afresh and unmaps
/// it on free, so each step faulted those pages in again; at 131k particles the dam break's neighbour search spent
/// most of its time so (docs/performance.md, "Memory").
void keep_freed_memory() {
#if defined(__GLIBC__)
  mallopt(M_MMAP_MAX, 0);
  mallopt(M_TRIM_THRESHOLD, std::numeric_limits<int>::max());
#endif
}

}  // namespace

int main(int argc, char** argv) {
  keep_freed_memory();
  try {
    std::vector<std::string> args(argv + 1, argv + argc);
    if (args.empty()) {
      std::cerr << kUsage;
      return 2;
    }
    const std::string cmd = args[0];
    if (cmd == "--help" || cmd == "-h" || cmd == "help") {
      std::cout << kUsage << "\n" << talus::app::kCompareUsage;
      return 0;
    }
    if (cmd == "--version") {
      std::cout << "talus " << TALUS_VERSION_STRING << " (" << talus::to_string(talus::host_fingerprint()) << ")\n";
      return 0;
    }
    if (cmd == "list") return cmd_list(std::vector<std::string>(args.begin() + 1, args.end()));
    if (cmd == "params") {
      const std::set<std::string> flags(args.begin() + 1, args.end());
      if (flags.count("--help") || flags.count("-h")) {
        std::cout << kParamsUsage;
        return 0;
      }
      if (flags.count("--all") && args.size() == 2 + flags.count("--markdown"))
        return cmd_params_all(flags.count("--markdown") != 0);
      if (args.size() != 2 || args[1].rfind("-", 0) == 0) {
        std::cerr << "talus params: expected a module name or --all\n\n" << kParamsUsage;
        return 2;
      }
      return cmd_params(args[1]);
    }
    if (cmd == "run") return cmd_run(argc, argv, std::vector<std::string>(args.begin() + 1, args.end()));
    if (cmd == "compare")
      return talus::app::cmd_compare(argc, argv, std::vector<std::string>(args.begin() + 1, args.end()));
    std::cerr << "talus: unknown command '" << cmd << "'"
              << talus::suggestion(cmd, {"run", "compare", "list", "params"})
              << "\n\n" << kUsage;
    return 2;
  } catch (const talus::InputError& e) {
    std::cerr << "error: " << e.what() << "\n";
    return 2;
  } catch (const talus::RunError& e) {
    std::cerr << "error: " << e.what() << "\n";
    return 3;
  } catch (const fs::filesystem_error& e) {
    std::cerr << "error: " << describe(e) << "\n";
    return 4;
  } catch (const std::exception& e) {
    std::cerr << "error: " << e.what() << "\n";
    return 4;
  }
}
