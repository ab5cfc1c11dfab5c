#include "sweep/plan.hpp"

#include <algorithm>
#include <cmath>
#include <cstdlib>
#include <filesystem>
#include <map>
#include <sstream>
#include <toml++/toml.h>

#include "core/error.hpp"
#include "core/hash.hpp"
#include "scenario/collapse.hpp"
#include "scenario/spec.hpp"
#include "setup/column.hpp"

namespace runout::sweep {
namespace fs = std::filesystem;

namespace {

// "file:line:col: " of a node (or "file: " when it has no position)
std::string at(const std::string& file, const toml::node& n) {
  const auto& b = n.source().begin;
  if (b.line == 0) return file + ": ";
  return file + ":" + std::to_string(b.line) + ":" + std::to_string(b.column) + ": ";
}

// a TOML value as TOML text
std::string toml_text(const toml::node& n) {
  std::ostringstream s;
  if (auto d = n.value_exact<double>()) {
    // shortest round-trip form, still a TOML float
    std::string t = fmt(*d);
    if (t.find_first_of(".eEni") == std::string::npos) t += ".0";
    return t;
  }
  if (const auto* a = n.as_array()) s << *a;
  else n.visit([&](const auto& v) { s << v; });
  return s.str();
}

// a TOML value as a plain label (strings unquoted, arrays joined with '+')
std::string label_text(const toml::node& n) {
  if (auto s = n.value_exact<std::string>()) return *s;
  if (auto d = n.value_exact<double>()) return fmt(*d);
  if (const auto* a = n.as_array()) {
    std::string out;
    for (const auto& e : *a) out += (out.empty() ? "" : "+") + label_text(e);
    return out.empty() ? "empty" : out;
  }
  return toml_text(n);
}

// dotted keys of [vary] (nested tables allowed) -> their lists
void flatten_vary(const toml::table& t, const std::string& prefix, std::vector<std::pair<std::string, const toml::node*>>& out) {
  for (const auto& [k, node] : t) {
    const std::string key = prefix.empty() ? std::string(k.str()) : prefix + "." + std::string(k.str());
    if (const auto* sub = node.as_table()) flatten_vary(*sub, key, out);
    else out.emplace_back(key, &node);
  }
}

// 64-bit FNV-1a, for name suffixes
std::uint64_t fnv1a(const std::string& s) {
  Fnv1a f;
  f.text(s);
  return f.h;
}

}  // namespace

std::string sanitize_component(const std::string& value) {
  // keep a small safe alphabet; everything else becomes '_'
  std::string s;
  for (unsigned char ch : value) {
    const bool ok = std::isalnum(ch) || ch == '.' || ch == '_' || ch == '+' || ch == '-';
    s += ok && ch < 128 ? char(ch) : '_';
  }
  // no "..", no leading '.', not empty, bounded length
  for (std::size_t p; (p = s.find("..")) != std::string::npos;) s[p] = '_';
  if (s.empty() || s[0] == '.') s.insert(s.begin(), '_');
  if (s.size() > 48) s.resize(48);
  if (s != value) {
    char h[16];
    std::snprintf(h, sizeof h, "~%06llx", static_cast<unsigned long long>(fnv1a(value) & 0xffffff));
    s += h;
  }
  return s;
}

std::string case_name(const std::vector<std::string>& keys, const std::vector<std::string>& labels) {
  std::string out;
  for (std::size_t i = 0; i < keys.size(); ++i) {
    const std::string last = keys[i].substr(keys[i].rfind('.') + 1);
    out += (i ? "_" : "") + sanitize_component(last) + "-" + sanitize_component(labels[i]);
  }
  return out;
}

const std::vector<SummaryColumn>& sweep_metric_keys() {
  using analysis::Metrics;
  using io::RunSummary;
  using io::metric_value;
  using io::summary_value;
  static const std::vector<SummaryColumn> keys = {
      {"final_runout_normalized", summary_value<&RunSummary::final_runout_normalized>},
      {"excess_pore_pressure_shear_plane_1tc", metric_value<&Metrics::excess_pore_pressure_shear_plane_1tc>},
      {"front_effective_stress_4tc", metric_value<&Metrics::front_effective_stress_4tc>},
      {"front_stress_ratio_4tc", metric_value<&Metrics::front_stress_ratio_4tc>},
      {"froude_peak", metric_value<&Metrics::froude_peak>},
      {"hydroplaning_duration_tc", metric_value<&Metrics::hydroplaning_duration_tc>},
      {"hydro_force_peak_normalized", metric_value<&Metrics::hydro_force_peak_normalized>},
      {"free_surface_normalized", metric_value<&Metrics::free_surface_normalized>},
      {"front_lift_peak", metric_value<&Metrics::front_lift_peak>},
      {"lift_off_duration_tc", metric_value<&Metrics::lift_off_duration_tc>},
      {"t_end_tau_c", summary_value<&RunSummary::t_end_tau_c>},
      {"at_rest", summary_value<&RunSummary::at_rest>},
      {"grains", summary_value<&RunSummary::grains>}};
  return keys;
}

Threshold threshold_volume(std::vector<ThresholdPoint> p) {
  std::sort(p.begin(), p.end(), [](const auto& a, const auto& b) { return a.volume_m2 < b.volume_m2; });
  if (p.empty()) return {std::nullopt, "no dry/submerged pairs"};
  const bool one = std::all_of(p.begin(), p.end(), [](const auto& q) { return q.deposits < 2; });
  const std::string spread = one ? " (one deposit per case: the spread between deposits was not measured)"
                                 : " (by more than the spread between deposits)";
  // the first volume from which on every difference is above its spread
  std::size_t k = p.size();
  while (k > 0 && p[k - 1].diff > p[k - 1].spread) --k;
  if (k == p.size()) return {std::nullopt, "not reached: submerged does not run further at the largest volume" + spread};
  if (k == 0) return {p[0].volume_m2, "at or below the smallest volume" + spread};
  const double v0 = p[k - 1].volume_m2, v1 = p[k].volume_m2;
  const double m0 = p[k - 1].diff - p[k - 1].spread, m1 = p[k].diff - p[k].spread;
  return {v0 + (0.0 - m0) * (v1 - v0) / (m1 - m0), "interpolated" + spread};
}

std::string csv_field(const std::string& s) {
  if (s.find_first_of(",\"\n\r") == std::string::npos) return s;
  std::string q = "\"";
  for (char ch : s) q += ch == '"' ? std::string("\"\"") : std::string(1, ch);
  return q + "\"";
}

std::vector<int> run_order(const Sweep& sw, std::vector<int> cases, const std::vector<double>& planned) {
  double lo = 1e300, hi = -1e300;
  std::size_t slopes = 0;
  for (const auto& vk : sw.vary)
    if (vk.key == "bed.slope_deg") slopes = vk.values.size();
  for (const auto& c : sw.cases) {
    lo = std::min(lo, c.config.bed.slope_deg);
    hi = std::max(hi, c.config.bed.slope_deg);
  }
  const auto tier = [&](int i) {
    const double s = sw.cases[std::size_t(i)].config.bed.slope_deg;
    return slopes >= 3 && s != lo && s != hi ? 1 : 0;
  };
  const auto plan = [&](int i) { return std::size_t(i) < planned.size() ? planned[std::size_t(i)] : 0.0; };
  std::stable_sort(cases.begin(), cases.end(), [&](int a, int b) {
    if (tier(a) != tier(b)) return tier(a) < tier(b);
    if (plan(a) != plan(b)) return plan(a) > plan(b);
    return a < b;
  });
  return cases;
}

Sweep load_sweep(const std::string& path) {
  Sweep sw;
  sw.file = path;
  toml::table root;
  try {
    root = toml::parse_file(path);
  } catch (const toml::parse_error& e) {
    const auto& b = e.source().begin;
    // (a file that is not there, or not readable: exit 4, as every command's missing input)
    if (b.line == 0) throw io_error("cannot read sweep file '" + path + "': " + std::string(e.description()));
    throw config_error(path + ":" + std::to_string(b.line) + ":" + std::to_string(b.column) +
                       ": TOML syntax error: " + std::string(e.description()));
  }

  // top-level keys: base, name, results, further_seeds, keep_fields, [vary], [set]
  const std::vector<std::string> top = {"base", "name", "results", "further_seeds", "keep_fields", "vary", "set"};
  for (const auto& [k, node] : root) {
    const std::string key(k.str());
    if (std::find(top.begin(), top.end(), key) == top.end()) {
      std::string msg = at(path, node) + "unknown sweep key '" + key + "'; allowed: base, name, results, further_seeds, keep_fields, [vary], [set]";
      if (auto s = closest(key, top)) msg += " (did you mean '" + *s + "'?)";
      throw config_error(msg);
    }
  }
  const auto* base = root.get("base");
  if (!base || !base->is_string())
    throw config_error(path + ": sweep key 'base' " + (base ? "= " + toml_text(*base) + " is not a string" : "is missing") +
                       "; allowed: the path of a config file, relative to the sweep file (base = \"../tiny.toml\")");
  const fs::path base_path = (fs::path(path).parent_path() / *base->value<std::string>()).lexically_normal();
  if (!fs::is_regular_file(base_path))
    throw config_error(at(path, *base) + "sweep key 'base' = " + toml_text(*base) + ": no config file at '" +
                       base_path.string() + "'; allowed: a config file, relative to the sweep file");
  sw.base = fs::absolute(base_path).lexically_normal().string();
  sw.name = fs::path(path).stem().string();
  if (const auto* n = root.get("name")) {
    if (!n->is_string()) throw config_error(at(path, *n) + "sweep key 'name' = " + toml_text(*n) + " is not a string");
    sw.name = *n->value<std::string>();
  }
  if (const auto* r = root.get("results")) {
    if (!r->is_string() || r->value<std::string>()->empty())
      throw config_error(at(path, *r) + "sweep key 'results' = " + toml_text(*r) +
                         " is not a folder; allowed: a folder, relative to the sweep file (results = \"../../results/study\")");
    sw.results = fs::absolute(fs::path(path).parent_path() / *r->value<std::string>()).lexically_normal().string();
  }
  if (const auto* k = root.get("keep_fields")) {
    if (!k->is_boolean())
      throw config_error(at(path, *k) + "sweep key 'keep_fields' = " + toml_text(*k) +
                         " is not true or false; allowed: true (a finished case keeps its run.h5 and run.xdmf) or false");
    sw.keep_fields = *k->value<bool>();
  }

  // [set]: fixed overrides of every case
  const auto keys = config_keys();
  const auto known_key = [&](const std::string& section, const std::string& key, const toml::node& n) {
    if (std::find(keys.begin(), keys.end(), key) != keys.end()) return;
    std::string msg = at(path, n) + "[" + section + "] key '" + key + "' is not a config key";
    if (auto s = closest(key, keys)) msg += "; did you mean '" + *s + "'?";
    else msg += "; allowed: any key of a run's resolved config.toml (e.g. bed.slope_deg)";
    throw config_error(msg);
  };
  if (const auto* s = root.get("set")) {
    const auto* t = s->as_table();
    if (!t) throw config_error(at(path, *s) + "sweep key 'set' must be a table of config keys to values");
    std::vector<std::pair<std::string, const toml::node*>> flat;
    flatten_vary(*t, "", flat);
    for (const auto& [key, node] : flat) {
      known_key("set", key, *node);
      sw.sets.push_back(key + "=" + toml_text(*node));
    }
  }

  // [vary]: dotted keys to non-empty lists, in file order
  const auto* v = root.get("vary");
  if (!v || !v->is_table())
    throw config_error(path + ": sweep needs a [vary] table of config keys to lists, e.g. \"bed.slope_deg\" = [0.0, 5.0]");
  std::vector<std::pair<std::string, const toml::node*>> flat;
  flatten_vary(*v->as_table(), "", flat);
  if (flat.empty()) throw config_error(at(path, *v) + "[vary] is empty; allowed: config keys to lists of values");
  std::stable_sort(flat.begin(), flat.end(), [](const auto& a, const auto& b) {
    const auto& pa = a.second->source().begin;
    const auto& pb = b.second->source().begin;
    return std::pair(pa.line, pa.column) < std::pair(pb.line, pb.column);
  });
  for (const auto& [key, node] : flat) {
    known_key("vary", key, *node);
    const auto* arr = node->as_array();
    if (!arr || arr->empty())
      throw config_error(at(path, *node) + "[vary] '" + key + "' = " + toml_text(*node) +
                         " is not a non-empty list; allowed: a list of values, e.g. [0.0, 2.5]");
    VaryKey vk{key, {}};
    for (const auto& e : *arr) vk.values.push_back({toml_text(e), label_text(e)});
    sw.vary.push_back(std::move(vk));
  }
  // further deposits: more setup.seed values, run for a column only where its first ones
  // leave submerged minus dry within twice their spread (further_deposits, sweep/run.hpp)
  std::size_t n_first_seeds = 0;
  if (const auto* fs_node = root.get("further_seeds")) {
    const auto* arr = fs_node->as_array();
    auto seed_key = std::find_if(sw.vary.begin(), sw.vary.end(), [](const VaryKey& k) { return k.key == "setup.seed"; });
    const bool wet = std::any_of(sw.vary.begin(), sw.vary.end(), [](const VaryKey& k) { return k.key == "fluid.enabled"; });
    if (!arr || arr->empty() || seed_key == sw.vary.end() || !wet)
      throw config_error(at(path, *fs_node) + "sweep key 'further_seeds' = " + toml_text(*fs_node) +
                         ": allowed: a non-empty list of setup.seed values, with setup.seed and fluid.enabled in [vary]");
    n_first_seeds = seed_key->values.size();
    for (const auto& e : *arr) {
      if (!e.is_integer())
        throw config_error(at(path, *fs_node) + "sweep key 'further_seeds': " + toml_text(e) + " is not a whole number");
      const VaryValue seed{toml_text(e), label_text(e)};
      if (std::any_of(seed_key->values.begin(), seed_key->values.end(), [&](const VaryValue& o) { return o.toml == seed.toml; }))
        throw config_error(at(path, *fs_node) + "sweep key 'further_seeds': " + seed.toml + " is already in [vary] setup.seed");
      seed_key->values.push_back(seed);
      sw.further_seeds.push_back(seed.toml);
    }
  }

  // each value must load (range, type, choices; the loader names what is allowed), next to
  // the first value of every other varied key (keys that go together, like column.area and
  // column.aspect_ratio, are then checked together)
  for (std::size_t k = 0; k < sw.vary.size(); ++k) {
    for (std::size_t i = 0; i < sw.vary[k].values.size(); ++i) {
      auto o = sw.sets;
      for (std::size_t m = 0; m < sw.vary.size(); ++m)
        o.push_back(sw.vary[m].key + "=" + sw.vary[m].values[m == k ? i : 0].toml);
      try {
        load_config(sw.base, o);
      } catch (const Error& e) {
        throw Error(e.code(), at(path, *flat[k].second) + "[vary] " + sw.vary[k].key + " = " +
                                  sw.vary[k].values[i].toml + ": " + e.what());
      }
    }
  }

  // the Cartesian product, last key fastest; every case loads and passes run --check
  std::size_t n = 1;
  for (const auto& vk : sw.vary) n *= vk.values.size();
  if (n > 100000) throw config_error(path + ": [vary] makes " + std::to_string(n) + " cases; allowed: <= 100000");
  std::vector<std::string> vkeys;
  for (const auto& vk : sw.vary) vkeys.push_back(vk.key);
  std::map<std::string, int> names;
  for (std::size_t i = 0; i < n; ++i) {
    SweepCase c;
    c.index = int(i);
    c.choice.resize(sw.vary.size());
    std::size_t rest = i;
    for (std::size_t k = sw.vary.size(); k-- > 0;) {
      c.choice[k] = rest % sw.vary[k].values.size();
      rest /= sw.vary[k].values.size();
    }
    c.overrides = sw.sets;
    std::vector<std::string> labels;
    std::string what;
    for (std::size_t k = 0; k < sw.vary.size(); ++k) {
      const auto& val = sw.vary[k].values[c.choice[k]];
      c.overrides.push_back(sw.vary[k].key + "=" + val.toml);
      labels.push_back(val.label);
      what += (k ? ", " : "") + sw.vary[k].key + " = " + val.toml;
    }
    c.name = case_name(vkeys, labels);
    for (std::size_t k = 0; k < sw.vary.size(); ++k)
      if (sw.vary[k].key == "setup.seed" && n_first_seeds > 0 && c.choice[k] >= n_first_seeds) c.further = true;
    try {
      c.config = load_config(sw.base, c.overrides);
      if (c.config.run.scenario == Scenario::collapse) {
        const scenario::CollapseSpec spec = scenario::compile(c.config);  // (and checks it)
        c.expected_seconds = spec.plan.expected_wall_s_max;
        c.volume_m2 = spec.area_m2;
        if (c.config.setup.cache) c.deposit_key = spec.deposit_key;
      }
    } catch (const Error& e) {
      throw Error(e.code(), path + ": case " + std::to_string(i) + " (" + what + "): " + e.what());
    }
    if (auto it = names.find(c.name); it != names.end())
      throw config_error(path + ": cases " + std::to_string(it->second) + " and " + std::to_string(i) +
                         " get the same folder name '" + c.name + "'; allowed: distinct values in each [vary] list");
    names[c.name] = int(i);
    sw.cases.push_back(std::move(c));
  }
  return sw;
}

}  // namespace runout::sweep
