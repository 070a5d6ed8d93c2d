#include "talus/params.hpp"

#include <cmath>
#include <cstdio>
#include <sstream>

namespace talus {

ParamSpec& ParamDecl::add(ParamSpec s) {
  for (const auto& e : data_->specs)
    if (e.name == s.name) throw std::logic_error("parameter '" + s.name + "' declared twice");
  data_->specs.push_back(std::move(s));
  return data_->specs.back();
}

static ParamSpec ranged(const std::string& name, ParamType t, Value def, const std::string& unit, Range r,
                        const std::string& doc) {
  ParamSpec s;
  s.name = name;
  s.type = t;
  s.default_value = std::move(def);
  s.unit = unit;
  s.min = r.min;
  s.max = r.max;
  s.min_open = r.min_open;
  s.max_open = r.max_open;
  s.doc = doc;
  return s;
}

ParamDecl& ParamDecl::real(const std::string& name, double def, const std::string& unit, Range range,
                           const std::string& doc) {
  add(ranged(name, ParamType::real, def, unit, range, doc));
  return *this;
}
ParamDecl& ParamDecl::real_required(const std::string& name, const std::string& unit, Range range,
                                    const std::string& doc) {
  add(ranged(name, ParamType::real, 0.0, unit, range, doc)).required = true;
  return *this;
}
ParamDecl& ParamDecl::integer(const std::string& name, long long def, Range range, const std::string& doc) {
  add(ranged(name, ParamType::integer, def, "", range, doc));
  return *this;
}
ParamDecl& ParamDecl::boolean(const std::string& name, bool def, const std::string& doc) {
  add(ranged(name, ParamType::boolean, def, "", Range::any(), doc));
  return *this;
}
ParamDecl& ParamDecl::string(const std::string& name, const std::string& def, const std::string& doc) {
  add(ranged(name, ParamType::string, def, "", Range::any(), doc));
  return *this;
}
ParamDecl& ParamDecl::choice(const std::string& name, const std::string& def, std::vector<std::string> choices,
                             const std::string& doc) {
  add(ranged(name, ParamType::choice, def, "", Range::any(), doc)).choices = std::move(choices);
  return *this;
}
ParamDecl& ParamDecl::reals(const std::string& name, std::vector<double> def, const std::string& unit, Range range,
                            const std::string& doc) {
  add(ranged(name, ParamType::reals, std::move(def), unit, range, doc));
  return *this;
}
ParamDecl& ParamDecl::table(const std::string& name, const std::string& doc) {
  add(ranged(name, ParamType::table, std::make_shared<Table>(), "", Range::any(), doc));
  return *this;
}
ParamDecl& ParamDecl::section(const std::string& name, const std::string& doc,
                              const std::function<void(ParamDecl&)>& body) {
  ParamDecl sub;
  body(sub);
  ParamSpec& s = add(ranged(name, ParamType::section, std::string(), "", Range::any(), doc));
  s.section = sub.data();
  return *this;
}
const ParamSpec* ParamDecl::find(const std::string& name) const {
  for (const auto& s : data_->specs)
    if (s.name == name) return &s;
  return nullptr;
}

// ---------------------------------------------------------------------------------------------------------- Params
void Params::set(const std::string& key, Value v, bool given, std::string location) {
  values_[key] = std::move(v);
  where_[key] = std::move(location);
  if (given)
    given_[key] = true;
  else
    given_.erase(key);
}

const Value& Params::get(const std::string& key) const {
  auto it = values_.find(key);
  if (it == values_.end())
    throw std::logic_error("parameter '" + key + "' of block '" + block_ + "' was not declared");
  return it->second;
}

double Params::real(const std::string& key) const {
  const Value& v = get(key);
  if (auto d = std::get_if<double>(&v)) return *d;
  if (auto i = std::get_if<long long>(&v)) return static_cast<double>(*i);
  throw std::logic_error("parameter '" + key + "' is not a real");
}
long long Params::integer(const std::string& key) const {
  const Value& v = get(key);
  if (auto i = std::get_if<long long>(&v)) return *i;
  throw std::logic_error("parameter '" + key + "' is not an integer");
}
bool Params::boolean(const std::string& key) const {
  const Value& v = get(key);
  if (auto b = std::get_if<bool>(&v)) return *b;
  throw std::logic_error("parameter '" + key + "' is not a boolean");
}
const std::string& Params::string(const std::string& key) const {
  const Value& v = get(key);
  if (auto s = std::get_if<std::string>(&v)) return *s;
  throw std::logic_error("parameter '" + key + "' is not a string");
}
const std::vector<double>& Params::reals(const std::string& key) const {
  const Value& v = get(key);
  if (auto s = std::get_if<std::vector<double>>(&v)) return *s;
  throw std::logic_error("parameter '" + key + "' is not a list of reals");
}
const Table& Params::table(const std::string& key) const {
  const Value& v = get(key);
  if (auto s = std::get_if<std::shared_ptr<Table>>(&v)) return **s;
  throw std::logic_error("parameter '" + key + "' is not a table");
}

void Params::fail(const std::string& key, const std::string& message) const {
  std::string where;
  auto it = where_.find(key);
  if (it != where_.end() && !it->second.empty()) where = it->second + ": ";
  else if (!file_.empty()) where = file_ + ": ";
  throw InputError(where + block_ + (block_.empty() ? "" : ".") + key + ": " + message);
}

// ---------------------------------------------------------------------------------------------------------- text
static std::string fmt_real(double d) {
  if (std::isinf(d)) return d > 0 ? ".inf" : "-.inf";
  char buf[64];
  std::snprintf(buf, sizeof buf, "%.12g", d);
  std::string s(buf);
  if (s.find_first_of(".eEn") == std::string::npos) s += ".0";
  return s;
}

std::string to_yaml(const Value& v) {
  if (auto d = std::get_if<double>(&v)) return fmt_real(*d);
  if (auto i = std::get_if<long long>(&v)) return std::to_string(*i);
  if (auto b = std::get_if<bool>(&v)) return *b ? "true" : "false";
  if (auto s = std::get_if<std::string>(&v)) {
    bool plain = !s->empty() && s->find_first_of(":#{}[],&*!|>'\"%@`") == std::string::npos && s->front() != ' ' &&
                 s->back() != ' ';
    return plain ? *s : "\"" + *s + "\"";
  }
  if (auto l = std::get_if<std::vector<double>>(&v)) {
    std::string out = "[";
    for (std::size_t k = 0; k < l->size(); ++k) out += (k ? ", " : "") + fmt_real((*l)[k]);
    return out + "]";
  }
  const auto& t = *std::get<std::shared_ptr<Table>>(v);
  std::string out = "{";
  for (std::size_t k = 0; k < t.entries.size(); ++k)
    out += (k ? ", " : "") + to_yaml(Value(t.entries[k].first)) + ": " + to_yaml(t.entries[k].second);
  return out + "}";
}

static std::string range_text(const ParamSpec& s) {
  const bool lo = std::isfinite(s.min), hi = std::isfinite(s.max);
  if (!lo && !hi) return "";
  // integer keys show integer bounds ([1, 10], not [1.0, 10.0])
  const auto bound = [&](double v) {
    if (s.type != ParamType::integer) return fmt_real(v);
    char buf[32];
    std::snprintf(buf, sizeof buf, "%.0f", v);
    return std::string(buf);
  };
  std::ostringstream o;
  o << (lo ? (s.min_open ? "(" : "[") : "(") << (lo ? bound(s.min) : "-inf") << ", "
    << (hi ? bound(s.max) : "inf") << (hi ? (s.max_open ? ")" : "]") : ")");
  return o.str();
}

std::string describe_range(const ParamSpec& s) { return range_text(s); }

static void emit(std::ostringstream& o, const ParamDeclData& d, int indent) {
  const std::string pad(indent, ' ');
  for (const auto& s : d.specs) {
    if (s.type == ParamType::section) {
      o << pad << "# " << s.doc << "\n" << pad << s.name << ":\n";
      emit(o, *s.section, indent + 2);
      continue;
    }
    std::string val = s.required ? "~" : to_yaml(s.default_value);
    std::string comment = s.doc;
    std::vector<std::string> notes;
    if (!s.unit.empty() && s.unit != "-") notes.push_back("[" + s.unit + "]");
    if (auto r = range_text(s); !r.empty()) notes.push_back("range " + r);
    if (s.type == ParamType::choice) {
      std::string c = "one of:";
      for (const auto& ch : s.choices) c += " " + ch;
      notes.push_back(c);
    }
    if (s.required) notes.push_back("required");
    for (const auto& n : notes) comment += "  " + n;
    o << pad << s.name << ": " << val << "  # " << comment << "\n";
  }
}

std::string declaration_yaml(const std::string& block_name, const std::string& module_name, const std::string& doc,
                             const ParamDecl& decl) {
  std::ostringstream o;
  o << "# " << module_name << ": " << doc << "\n";
  o << block_name << ":\n  type: " << module_name << "\n";
  emit(o, *decl.data(), 2);
  return o.str();
}

}  // namespace talus
