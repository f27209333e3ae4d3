#include "io/fuzzy_files.h"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <map>
#include <sstream>

#include "io/csv.h"
#include "io/files.h"

namespace fassmc {
namespace {

constexpr std::uintmax_t kMaxFuzzyFileBytes = std::uintmax_t{64} << 20;

// ---------------------------------------------------------------------------
// What both readers produce: the variables, their terms and the rules as the
// file states them, each with its line; one function (MakeSnapshot) then
// decides whether the project's fuzzy system can be that.

enum class TermShape { kGaussian, kTriangle, kLeftShoulder, kRightShoulder, kConstant };

struct Term {
  std::string name;
  TermShape shape = TermShape::kConstant;
  double center = 0.0, width = 0.0;  // memberships
  double value = 0.0;                // constant outputs
  int line = 0;
};

struct Variable {
  std::string name;
  std::vector<Term> terms;
  int line = 0;
};

struct Rule {
  std::vector<int> antecedent;  // per input: term index from 1, 0 none
  std::vector<int> consequent;  // per output: term index from 1, 0 none
  int line = 0;
};

struct RuleBase {
  std::string file;
  std::vector<Variable> inputs, outputs;
  std::vector<Rule> rules;
  int rules_line = 0;  // where the rules begin

  [[noreturn]] void Fail(int line, const std::string& message) const {
    throw ConfigError(file, line > 0 ? "line " + std::to_string(line) : "", message);
  }
};

std::string Text(double x) { return FormatExact(x); }

// How many inputs a rule's antecedent names (its nonzero entries).
int InputsInRule(const std::vector<int>& antecedent) {
  return static_cast<int>(std::count_if(antecedent.begin(), antecedent.end(), [](int k) { return k != 0; }));
}

// Rule k's membership of every input (grid), from 1.
std::vector<int> GridIndices(int k, int n, int m) {
  std::vector<int> idx(n);
  for (int i = n - 1; i >= 0; --i) {
    idx[i] = k % m + 1;
    k /= m;
  }
  return idx;
}

// The number of inputs, 1 to 12, with one output per input.
int CheckVariableCounts(const RuleBase& rb) {
  const int n = static_cast<int>(rb.inputs.size());
  if (n < 1 || n > 12) rb.Fail(0, "expected 1 to 12 inputs, got " + std::to_string(n));
  if (static_cast<int>(rb.outputs.size()) != n) {
    rb.Fail(0, "expected one output per input (" + std::to_string(n) + "), got " + std::to_string(rb.outputs.size()) +
                   " (the outputs are the joints' torques, the inputs their sliding variables)");
  }
  return n;
}

// The shape membership j of m must have, and in *what how a message says it:
// Gaussians throughout, or triangles between a left and a right shoulder.
TermShape ExpectedShape(bool gaussian, int j, int m, const char** what) {
  if (gaussian) {
    *what = "a Gaussian, as the first input's first membership";
    return TermShape::kGaussian;
  }
  *what = j == 0       ? "a left shoulder (1 below its centre, then linear down to 0)"
          : j == m - 1 ? "a right shoulder (linear up to 1 at its centre, 1 above)"
                       : "a symmetric triangle (triangular memberships have shoulders at both ends)";
  return j == 0 ? TermShape::kLeftShoulder : j == m - 1 ? TermShape::kRightShoulder : TermShape::kTriangle;
}

// Input v's m memberships, each of the expected shape, with a finite centre,
// a positive width and centres increasing, appended to s's centres and widths.
void AddInputMemberships(const RuleBase& rb, const Variable& v, FuzzySnapshot* s) {
  const int m = s->fuzzy.count;
  const bool gaussian = s->fuzzy.membership == MembershipType::kGaussian;
  if (static_cast<int>(v.terms.size()) != m) {
    rb.Fail(v.line, "input " + v.name + " has " + std::to_string(v.terms.size()) + " memberships, input " +
                        rb.inputs[0].name + " " + std::to_string(m) + " (every input has as many)");
  }
  std::vector<double> c, w;
  for (int j = 0; j < m; ++j) {
    const Term& t = v.terms[j];
    const char* what = nullptr;
    if (t.shape != ExpectedShape(gaussian, j, m, &what)) rb.Fail(t.line, std::string("membership ") + t.name + ": expected " + what);
    if (!(t.width > 0) || !std::isfinite(t.width) || !std::isfinite(t.center)) {
      rb.Fail(t.line, "membership " + t.name + ": expected a finite centre and a positive width");
    }
    if (j > 0 && !(t.center > c.back())) {
      rb.Fail(t.line, "membership " + t.name + ": expected centres increasing in the order of the memberships");
    }
    c.push_back(t.center);
    w.push_back(t.width);
  }
  s->fuzzy.centers.push_back(c);
  s->fuzzy.widths.push_back(w);
}

// The memberships of every input: 2 to 15, as many and of the same kind as
// the first input's (its first membership says Gaussian or triangular).
void ReadMemberships(const RuleBase& rb, FuzzySnapshot* s) {
  const int m = static_cast<int>(rb.inputs[0].terms.size());
  if (m < 2 || m > 15) rb.Fail(rb.inputs[0].line, "expected 2 to 15 memberships per input, got " + std::to_string(m));
  const bool gaussian = rb.inputs[0].terms[0].shape == TermShape::kGaussian;
  s->fuzzy.membership = gaussian ? MembershipType::kGaussian : MembershipType::kTriangular;
  s->fuzzy.count = m;
  for (const Variable& v : rb.inputs) AddInputMemberships(rb, v, s);
}

// Every output term a constant (Takagi-Sugeno of order 0).
void CheckConstantOutputs(const RuleBase& rb) {
  for (const Variable& v : rb.outputs) {
    for (const Term& t : v.terms) {
      if (t.shape != TermShape::kConstant) rb.Fail(t.line, "output term " + t.name + ": expected a constant");
    }
  }
}

// The structure from the first rule: every input in it (grid, at most 20000
// rules), or one (per joint).
void ReadStructure(const RuleBase& rb, FuzzySnapshot* s) {
  if (rb.rules.empty()) rb.Fail(rb.rules_line, "no rules");
  const int n = s->inputs, m = s->fuzzy.count;
  const bool grid = n == 1 || InputsInRule(rb.rules[0].antecedent) != 1;
  s->fuzzy.structure = grid ? FuzzyStructure::kGrid : FuzzyStructure::kPerJoint;
  if (grid && std::pow(double(m), n) > 20000) rb.Fail(rb.inputs[0].line, "a grid of more than 20000 rules");
}

// W(k, o) from rule r's consequent for output o; seen(k, o), the line that
// set it, makes a second rule of the same antecedent an error.
void SetWeight(const RuleBase& rb, const Rule& r, int k, int o, FuzzySnapshot* s, std::vector<std::vector<int>>* seen) {
  if (r.consequent[o] == 0) rb.Fail(r.line, "the rule gives no value to output " + rb.outputs[o].name);
  if ((*seen)[k][o]) rb.Fail(r.line, "the same antecedent as the rule of line " + std::to_string((*seen)[k][o]));
  s->W[k][o] = rb.outputs[o].terms[r.consequent[o] - 1].value;
  (*seen)[k][o] = r.line;
}

// A grid rule: every input in it, a value for every output, in the row of
// its combination of memberships.
void SetGridRule(const RuleBase& rb, const Rule& r, FuzzySnapshot* s, std::vector<std::vector<int>>* seen) {
  const int n = s->inputs, m = s->fuzzy.count;
  if (InputsInRule(r.antecedent) != n) {
    rb.Fail(r.line, "expected every input in the rule, as in the first rule (a grid of " + std::to_string(s->num_rules()) +
                        " rules)");
  }
  int k = 0;
  for (int i = 0; i < n; ++i) k = k * m + (r.antecedent[i] - 1);
  for (int o = 0; o < n; ++o) SetWeight(rb, r, k, o, s, seen);
}

// A per-joint rule: one input i in it, a value for output i only, in the row
// of input i's membership.
void SetPerJointRule(const RuleBase& rb, const Rule& r, FuzzySnapshot* s, std::vector<std::vector<int>>* seen) {
  const int n = s->inputs;
  if (InputsInRule(r.antecedent) != 1) rb.Fail(r.line, "expected one input in the rule, as in the first rule (one system per joint)");
  int i = 0;
  while (r.antecedent[i] == 0) ++i;
  for (int o = 0; o < n; ++o) {
    if (o != i && r.consequent[o] != 0) {
      rb.Fail(r.line, "a per-joint rule on input " + rb.inputs[i].name + " gives a value to output " +
                          rb.outputs[o].name + " (only to output " + rb.outputs[i].name + ")");
    }
  }
  SetWeight(rb, r, r.antecedent[i] - 1, i, s, seen);
}

// The words of the combination that rule k of output o stands for:
// "s1 is m1 and s2 is m3" (grid), "s2 is m3" (per joint).
std::string RuleCombination(const RuleBase& rb, const FuzzySnapshot& s, int k, int o) {
  if (s.fuzzy.structure != FuzzyStructure::kGrid) return rb.inputs[o].name + " is " + rb.inputs[o].terms[k].name;
  const std::vector<int> idx = GridIndices(k, s.inputs, s.fuzzy.count);
  std::string which;
  for (int i = 0; i < s.inputs; ++i) which += (i ? " and " : "") + rb.inputs[i].name + " is " + rb.inputs[i].terms[idx[i] - 1].name;
  return which;
}

// W from the rules, each checked against the structure; every entry must be
// set by one rule.
void ReadWeights(const RuleBase& rb, FuzzySnapshot* s) {
  const int n = s->inputs, rules = s->num_rules();
  const bool grid = s->fuzzy.structure == FuzzyStructure::kGrid;
  s->W.assign(rules, std::vector<double>(n, 0.0));
  std::vector<std::vector<int>> seen(rules, std::vector<int>(n, 0));  // the line that set W(k, i)
  for (const Rule& r : rb.rules) {
    if (grid) {
      SetGridRule(rb, r, s, &seen);
    } else {
      SetPerJointRule(rb, r, s, &seen);
    }
  }
  for (int k = 0; k < rules; ++k) {
    for (int o = 0; o < n; ++o) {
      if (!seen[k][o]) rb.Fail(rb.rules_line, "no rule for \"" + RuleCombination(rb, *s, k, o) + "\" (every combination needs one)");
    }
  }
}

// The rule base as the project's fuzzy system (ConfigError naming the line otherwise).
FuzzySnapshot MakeSnapshot(const RuleBase& rb) {
  FuzzySnapshot s;
  s.inputs = CheckVariableCounts(rb);
  ReadMemberships(rb, &s);
  CheckConstantOutputs(rb);
  ReadStructure(rb, &s);
  ReadWeights(rb, &s);
  CheckedAt(rb.file, "", [&] { s.Resolve(); });
  return s;
}

// ---------------------------------------------------------------------------
// Writing.

double InputMargin(const FuzzySnapshot& s, int i) {
  const auto& c = s.fuzzy.centers[i];
  return c.back() - c.front();
}

std::pair<double, double> OutputRange(const FuzzySnapshot& s, int o) {
  double lo = s.W[0][o], hi = s.W[0][o];
  for (const auto& row : s.W) {
    lo = std::min(lo, row[o]);
    hi = std::max(hi, row[o]);
  }
  if (!(hi > lo)) {
    lo -= 1.0;
    hi += 1.0;
  }
  return {lo, hi};
}

// ---------------------------------------------------------------------------
// Reading, shared by both formats.

std::vector<std::string> Lines(const std::string& text) {
  std::vector<std::string> lines;
  std::istringstream in(text);
  std::string line;
  while (std::getline(in, line)) lines.push_back(line);
  return lines;
}

// Calls f(line, l) for every line l of `text` (trimmed, numbered from 1) that
// is neither blank nor a comment, one that begins with a character of `comments`.
template <class F>
void ForEachLine(const std::string& text, const std::string& comments, F&& f) {
  const std::vector<std::string> lines = Lines(text);
  for (size_t li = 0; li < lines.size(); ++li) {
    const std::string l = Trim(lines[li]);
    if (l.empty() || comments.find(l[0]) != std::string::npos) continue;
    f(static_cast<int>(li) + 1, l);
  }
}

// A number as the formats write it (also Inf, -Inf); false otherwise.
bool ParseNumber(std::string t, double* x) {
  t = Trim(t);
  std::string lower = t;
  std::transform(lower.begin(), lower.end(), lower.begin(), [](unsigned char ch) { return std::tolower(ch); });
  if (lower == "inf" || lower == "+inf") {
    *x = INFINITY;
    return true;
  }
  if (lower == "-inf") {
    *x = -INFINITY;
    return true;
  }
  if (t.empty()) return false;
  char* end = nullptr;
  *x = std::strtod(t.c_str(), &end);
  return end == t.c_str() + t.size() && std::isfinite(*x);
}

std::vector<std::string> Words(const std::string& s) {
  std::istringstream in(s);
  std::vector<std::string> w;
  std::string x;
  while (in >> x) w.push_back(x);
  return w;
}

// A membership shape of a format: its name there, its number of
// parameters, and how they make one of the project's memberships (an empty
// string) or why they do not.
struct TermKind {
  const char* type;
  size_t params;
  std::string (*make)(const std::vector<double>& p, Term* t);
};

std::string Gaussian(double center, double width, Term* t) {
  t->shape = TermShape::kGaussian;
  t->center = center;
  t->width = width;
  return "";
}

// Corners a, b, c: only a symmetric triangle is the project's.
std::string Triangle(double a, double b, double c, Term* t) {
  if (!(std::abs((b - a) - (c - b)) <= 1e-9 * (std::abs(a) + std::abs(b) + std::abs(c)))) {
    return "expected a symmetric triangle, corners c - w, c, c + w";
  }
  t->shape = TermShape::kTriangle;
  t->center = b;
  t->width = 0.5 * (c - a);
  return "";
}

std::string Shoulder(TermShape side, double center, double width, Term* t) {
  t->shape = side;
  t->center = center;
  t->width = width;
  return "";
}

// A trapezoid a b c d with an infinite corner is a shoulder: [-inf b c d] is
// 1 up to c whatever b (the limit of the rising side as its foot goes to
// -inf), [a b c inf] 1 from b on.
std::string TrapezoidShoulder(const std::vector<double>& p, Term* t) {
  if (p[0] == -INFINITY && p[1] <= p[2] && std::isfinite(p[2]) && std::isfinite(p[3])) {
    return Shoulder(TermShape::kLeftShoulder, p[2], p[3] - p[2], t);
  }
  if (p[3] == INFINITY && p[1] <= p[2] && std::isfinite(p[0]) && std::isfinite(p[1])) {
    return Shoulder(TermShape::kRightShoulder, p[1], p[1] - p[0], t);
  }
  return "expected a shoulder, [-inf c-w c c+w] or [c-w c c+w inf]";
}

// fuzzylite's ramp, start end: 0 at start, 1 at end and beyond.
std::string RampShoulder(const std::vector<double>& p, Term* t) {
  if (!std::isfinite(p[0]) || !std::isfinite(p[1]) || p[0] == p[1]) return "expected two different finite ends";
  return Shoulder(p[0] > p[1] ? TermShape::kLeftShoulder : TermShape::kRightShoulder, p[1], std::abs(p[0] - p[1]), t);
}

// A term `name TYPE p...` of a format's `kinds`, or of its constant output
// type `constant` (outputs). `height` allows one more parameter, the
// term's height, which must then be 1.
Term MakeTerm(const RuleBase& rb, int line, const std::string& name, const std::string& type, std::vector<double> p,
              bool output, bool height, const std::vector<TermKind>& kinds, const std::string& constant) {
  auto need = [&](size_t k) {
    if (height && p.size() == k + 1 && p[k] == 1.0) p.pop_back();
    if (p.size() != k) {
      rb.Fail(line, type + " " + name + ": expected " + std::to_string(k) + " parameters" + (height ? " (height 1)" : "") +
                        ", got " + std::to_string(p.size()));
    }
  };
  Term t;
  t.line = line;
  t.name = name;
  if (output) {
    if (type != constant) {
      rb.Fail(line, "output term " + name + ": expected a " + constant + " (a Takagi-Sugeno system of order 0), got " + type);
    }
    need(1);
    if (!std::isfinite(p[0])) rb.Fail(line, "output term " + name + ": expected a finite constant");
    t.value = p[0];
    return t;
  }
  std::string names;
  for (const TermKind& k : kinds) {
    names += (names.empty() ? "" : ", ") + std::string(k.type);
    if (type != k.type) continue;
    need(k.params);
    const std::string why = k.make(p, &t);
    if (!why.empty()) rb.Fail(line, type + " " + name + ": " + why);
    return t;
  }
  rb.Fail(line, "membership " + name + ": expected one of " + names + ", got " + type);
}

// ---------------------------------------------------------------------------
// .fis

// Key=Value of a .fis line; false when it has no '='.
bool FisKeyValue(const std::string& line, std::string* key, std::string* value) {
  const size_t eq = line.find('=');
  if (eq == std::string::npos) return false;
  *key = Trim(line.substr(0, eq));
  *value = Trim(line.substr(eq + 1));
  return true;
}

std::string FisString(const RuleBase& rb, int line, const std::string& value) {
  if (value.size() < 2 || value.front() != '\'' || value.back() != '\'') {
    rb.Fail(line, "expected a quoted text ('...'), got " + value);
  }
  return value.substr(1, value.size() - 2);
}

std::vector<double> FisNumbers(const RuleBase& rb, int line, const std::string& value, const std::string& what) {
  std::string v = Trim(value);
  if (v.size() < 2 || v.front() != '[' || v.back() != ']') rb.Fail(line, "expected [numbers] for " + what + ", got " + value);
  std::vector<double> out;
  std::string body = v.substr(1, v.size() - 2);
  std::replace(body.begin(), body.end(), ',', ' ');
  for (const std::string& w : Words(body)) {
    double x;
    if (!ParseNumber(w, &x)) rb.Fail(line, what + ": expected a number, got \"" + w + "\"");
    out.push_back(x);
  }
  return out;
}

int FisCount(const RuleBase& rb, int line, const std::string& value, const std::string& key, int lo, int hi) {
  double x;
  if (!ParseNumber(value, &x) || x != std::floor(x) || x < lo || x > hi) {
    rb.Fail(line, key + ": expected an integer from " + std::to_string(lo) + " to " + std::to_string(hi) + ", got " + value);
  }
  return static_cast<int>(x);
}

// MFk='name':'type',[params]
Term FisTerm(const RuleBase& rb, int line, const std::string& value, bool output) {
  const size_t colon = value.find("':'");
  const size_t comma = value.find("',", colon == std::string::npos ? 0 : colon + 3);
  if (value.empty() || value[0] != '\'' || colon == std::string::npos || comma == std::string::npos) {
    rb.Fail(line, "expected 'name':'type',[parameters], got " + value);
  }
  const std::string name = value.substr(1, colon - 1), type = value.substr(colon + 3, comma - colon - 3);
  // gaussmf [w c]; trimf [a b c]; trapmf with an infinite corner; and the
  // rampmf [start end] that fuzzylite writes into the .fis files it converts.
  static const std::vector<TermKind> kinds = {
      {"gaussmf", 2, [](const std::vector<double>& p, Term* t) { return Gaussian(p[1], p[0], t); }},
      {"trimf", 3, [](const std::vector<double>& p, Term* t) { return Triangle(p[0], p[1], p[2], t); }},
      {"trapmf", 4, TrapezoidShoulder},
      {"rampmf", 2, RampShoulder}};
  return MakeTerm(rb, line, name, type, FisNumbers(rb, line, value.substr(comma + 2), "the parameters of " + name),
                  output, false, kinds, "constant");
}

// What a .fis parse carries from line to line: the rule base so far, the
// section it is in, the counts [System] declares, and the AndMethod (checked
// once the rules say whether they use it).
struct FisParse {
  RuleBase rb;
  enum class Section { kNone, kSystem, kInput, kOutput, kRules } section = Section::kNone;
  int num_inputs = -1, num_outputs = -1, num_rules = -1;
  std::vector<int> num_mfs_in, num_mfs_out;
  Variable* var = nullptr;  // the [InputK] or [OutputK] being read
  int* var_mfs = nullptr;   // its NumMFs, -1 until given
  bool output = false;      // whether it is an output
  std::map<std::string, int> system_seen;  // the [System] keys, with their lines
  std::string and_method = "min";          // MATLAB's default
  int and_line = 0;
};

// [InputK] or [OutputK]: the next variable of its kind, once [System] has
// said how many there are.
void BeginFisVariable(FisParse* p, int line, const std::string& name) {
  RuleBase& rb = p->rb;
  p->output = name[0] == 'O';
  const bool output = p->output;
  if (p->num_inputs < 0) rb.Fail(line, "expected [System] with NumInputs and NumOutputs first");
  auto& vars = output ? rb.outputs : rb.inputs;
  const int expected = static_cast<int>(vars.size()) + 1;
  if (name != std::string(output ? "Output" : "Input") + std::to_string(expected)) {
    rb.Fail(line, "expected [" + std::string(output ? "Output" : "Input") + std::to_string(expected) + "], got [" + name + "]");
  }
  if (expected > (output ? p->num_outputs : p->num_inputs)) rb.Fail(line, "more sections than NumInputs or NumOutputs say");
  vars.push_back(Variable{});
  p->var = &vars.back();
  p->var->line = line;
  p->var->name = name;
  (output ? p->num_mfs_out : p->num_mfs_in).push_back(-1);
  p->var_mfs = &(output ? p->num_mfs_out : p->num_mfs_in).back();
  p->section = output ? FisParse::Section::kOutput : FisParse::Section::kInput;
}

// A section header [name]: System, InputK, OutputK or Rules.
void BeginFisSection(FisParse* p, int line, const std::string& name) {
  if (name == "System") {
    p->section = FisParse::Section::kSystem;
  } else if (name == "Rules") {
    p->section = FisParse::Section::kRules;
    p->rb.rules_line = line;
  } else if (name.rfind("Input", 0) == 0 || name.rfind("Output", 0) == 0) {
    BeginFisVariable(p, line, name);
  } else {
    p->rb.Fail(line, "unknown section [" + name + "] (expected System, InputK, OutputK or Rules)");
  }
}

// A quoted value that must be `expected` ('sugeno', 'wtaver'); `why` says
// what else would mean.
void RequireFisString(const RuleBase& rb, int line, const std::string& value, const char* what,
                      const std::string& expected, const std::string& why) {
  const std::string v = FisString(rb, line, value);
  if (v != expected) rb.Fail(line, std::string(what) + ": expected '" + expected + "' (" + why + "), got '" + v + "'");
}

// A Key=Value line of [System], each key at most once.
void ReadFisSystemLine(FisParse* p, int line, const std::string& l) {
  const RuleBase& rb = p->rb;
  std::string key, value;
  if (!FisKeyValue(l, &key, &value)) rb.Fail(line, "expected Key=Value");
  if (p->system_seen.count(key)) rb.Fail(line, key + " given twice (first on line " + std::to_string(p->system_seen[key]) + ")");
  p->system_seen[key] = line;
  if (key == "Name") {
    FisString(rb, line, value);
  } else if (key == "Version") {
  } else if (key == "Type") {
    RequireFisString(rb, line, value, "Type", "sugeno", "a Takagi-Sugeno system; Mamdani outputs are not representable");
  } else if (key == "NumInputs") {
    p->num_inputs = FisCount(rb, line, value, key, 1, 12);
  } else if (key == "NumOutputs") {
    p->num_outputs = FisCount(rb, line, value, key, 1, 12);
  } else if (key == "NumRules") {
    p->num_rules = FisCount(rb, line, value, key, 1, 20000 * 12);
  } else if (key == "AndMethod") {
    p->and_method = FisString(rb, line, value);  // checked once the rules say whether they use it
    p->and_line = line;
  } else if (key == "OrMethod") {
    FisString(rb, line, value);  // no rule may use OR
  } else if (key == "ImpMethod" || key == "AggMethod") {
    FisString(rb, line, value);  // a weighted average of constants uses neither
  } else if (key == "DefuzzMethod") {
    RequireFisString(rb, line, value, "DefuzzMethod", "wtaver", "the weighted average of the rules' constants");
  } else {
    rb.Fail(line, "unknown key " + key + " in [System]");
  }
}

// A Key=Value line of [InputK] or [OutputK]: its name, range, NumMFs and
// memberships MF1, MF2, ... in order.
void ReadFisVariableLine(FisParse* p, int line, const std::string& l) {
  const RuleBase& rb = p->rb;
  Variable* var = p->var;
  std::string key, value;
  if (!FisKeyValue(l, &key, &value)) rb.Fail(line, "expected Key=Value");
  if (key == "Name") {
    var->name = FisString(rb, line, value);
  } else if (key == "Range") {
    const std::vector<double> r = FisNumbers(rb, line, value, "Range");
    if (r.size() != 2 || !(r[0] <= r[1])) rb.Fail(line, "Range: expected [low high]");
  } else if (key == "NumMFs") {
    *p->var_mfs = FisCount(rb, line, value, key, 1, 20000);
  } else if (key.rfind("MF", 0) == 0) {
    if (*p->var_mfs < 0) rb.Fail(line, "expected NumMFs before the memberships");
    const std::string expected = "MF" + std::to_string(var->terms.size() + 1);
    if (key != expected) rb.Fail(line, "expected " + expected + ", got " + key);
    if (static_cast<int>(var->terms.size()) >= *p->var_mfs) rb.Fail(line, "more memberships than NumMFs");
    var->terms.push_back(FisTerm(rb, line, value, p->output));
  } else {
    rb.Fail(line, "unknown key " + key + " in [" + std::string(p->output ? "Output" : "Input") + "]");
  }
}

// One side of a rule line: a membership number from 1 (0 none) for each of
// `vars`, appended to *out.
void ReadFisRuleIndices(const RuleBase& rb, int line, const std::string& part, const std::vector<Variable>& vars,
                        std::vector<int>* out) {
  for (const std::string& w : Words(part)) {
    double x;
    if (!ParseNumber(w, &x) || x != std::floor(x)) rb.Fail(line, "expected membership numbers, got \"" + w + "\"");
    if (x < 0) rb.Fail(line, "a negated membership (" + w + ") is not representable");
    const size_t i = out->size();
    if (i >= vars.size()) {
      rb.Fail(line, "expected " + std::to_string(vars.size()) + " numbers before and after the comma, got more");
    }
    if (x > static_cast<double>(vars[i].terms.size())) rb.Fail(line, vars[i].name + " has no membership " + w);
    out->push_back(static_cast<int>(x));
  }
  if (out->size() != vars.size()) {
    rb.Fail(line, "expected " + std::to_string(vars.size()) + " numbers before and after the comma, got " + std::to_string(out->size()));
  }
}

// A line of [Rules], "i1 ... in, o1 ... om (weight) : connection", after
// every variable's section; weight and connection (AND) must be 1.
Rule ReadFisRule(const FisParse& p, int line, const std::string& l) {
  const RuleBase& rb = p.rb;
  const size_t comma = l.find(','), open = l.find('('), close = l.find(')'), colon = l.find(':');
  if (comma == std::string::npos || open == std::string::npos || close == std::string::npos ||
      colon == std::string::npos || !(comma < open && open < close && close < colon)) {
    rb.Fail(line, "expected a rule \"inputs, outputs (weight) : connection\"");
  }
  Rule r;
  r.line = line;
  if (static_cast<int>(rb.inputs.size()) != p.num_inputs || static_cast<int>(rb.outputs.size()) != p.num_outputs) {
    rb.Fail(line, "expected every [InputK] and [OutputK] section before the rules");
  }
  ReadFisRuleIndices(rb, line, l.substr(0, comma), rb.inputs, &r.antecedent);
  ReadFisRuleIndices(rb, line, l.substr(comma + 1, open - comma - 1), rb.outputs, &r.consequent);
  double weight, connection;
  if (!ParseNumber(l.substr(open + 1, close - open - 1), &weight) || weight != 1.0) {
    rb.Fail(line, "expected rule weight (1), got (" + l.substr(open + 1, close - open - 1) + ")");
  }
  if (!ParseNumber(l.substr(colon + 1), &connection) || connection != 1.0) {
    rb.Fail(line, "expected connection 1 (AND); OR rules are not representable");
  }
  return r;
}

// A line that is not a section header, read by the section it is in.
void ReadFisLine(FisParse* p, int line, const std::string& l) {
  switch (p->section) {
    case FisParse::Section::kNone:
      p->rb.Fail(line, "expected [System] first");
    case FisParse::Section::kSystem:
      ReadFisSystemLine(p, line, l);
      break;
    case FisParse::Section::kInput:
    case FisParse::Section::kOutput:
      ReadFisVariableLine(p, line, l);
      break;
    case FisParse::Section::kRules:
      p->rb.rules.push_back(ReadFisRule(*p, line, l));
      break;
  }
}

// After the last line: the sections, memberships and rules the counts of
// [System] and of each variable declare, and the AndMethod the rules need.
void CheckFisCounts(const FisParse& p) {
  const RuleBase& rb = p.rb;
  if (p.num_inputs < 0 || p.num_outputs < 0) rb.Fail(0, "expected [System] with NumInputs and NumOutputs");
  if (static_cast<int>(rb.inputs.size()) != p.num_inputs || static_cast<int>(rb.outputs.size()) != p.num_outputs) {
    rb.Fail(0, "NumInputs and NumOutputs say " + std::to_string(p.num_inputs) + " and " + std::to_string(p.num_outputs) +
                   ", the file has " + std::to_string(rb.inputs.size()) + " and " + std::to_string(rb.outputs.size()));
  }
  for (size_t v = 0; v < rb.inputs.size() + rb.outputs.size(); ++v) {
    const bool out = v >= rb.inputs.size();
    const Variable& x = out ? rb.outputs[v - rb.inputs.size()] : rb.inputs[v];
    const int want = out ? p.num_mfs_out[v - rb.inputs.size()] : p.num_mfs_in[v];
    if (static_cast<int>(x.terms.size()) != want) {
      rb.Fail(x.line, x.name + ": NumMFs says " + std::to_string(want) + ", the section has " + std::to_string(x.terms.size()));
    }
  }
  for (const Rule& r : rb.rules) {
    if (InputsInRule(r.antecedent) > 1 && p.and_method != "prod") {
      rb.Fail(p.and_line ? p.and_line : r.line, "AndMethod: expected 'prod' (rules are products of their memberships), got '" +
                                                    p.and_method + "'");
    }
  }
  if (p.num_rules >= 0 && static_cast<int>(rb.rules.size()) != p.num_rules) {
    rb.Fail(rb.rules_line, "NumRules says " + std::to_string(p.num_rules) + ", the file has " + std::to_string(rb.rules.size()));
  }
}

// ---------------------------------------------------------------------------
// .fll

// "key: value" of a .fll line (after its indentation); false without ':'.
bool FllKeyValue(const std::string& line, std::string* key, std::string* value) {
  const size_t colon = line.find(':');
  if (colon == std::string::npos) return false;
  *key = Trim(line.substr(0, colon));
  *value = Trim(line.substr(colon + 1));
  return true;
}

Term FllTerm(const RuleBase& rb, int line, const std::string& value, bool output) {
  const std::vector<std::string> w = Words(value);
  if (w.size() < 2) rb.Fail(line, "expected term: NAME TYPE parameters, got " + value);
  std::vector<double> p;
  for (size_t k = 2; k < w.size(); ++k) {
    double x;
    if (!ParseNumber(w[k], &x)) rb.Fail(line, w[1] + " " + w[0] + ": expected a number, got \"" + w[k] + "\"");
    p.push_back(x);
  }
  // Gaussian c w; Triangle a b c; Ramp start end; and the Trapezoid with an
  // infinite corner that fuzzylite writes for a .fis file's shoulders.
  static const std::vector<TermKind> kinds = {
      {"Gaussian", 2, [](const std::vector<double>& p, Term* t) { return Gaussian(p[0], p[1], t); }},
      {"Triangle", 3, [](const std::vector<double>& p, Term* t) { return Triangle(p[0], p[1], p[2], t); }},
      {"Ramp", 2, RampShoulder},
      {"Trapezoid", 4, TrapezoidShoulder}};
  return MakeTerm(rb, line, w[0], w[1], p, output, true, kinds, "Constant");
}

int FindByName(const std::vector<Variable>& vars, const std::string& name) {
  for (size_t i = 0; i < vars.size(); ++i) {
    if (vars[i].name == name) return static_cast<int>(i);
  }
  return -1;
}

int FindTerm(const Variable& v, const std::string& name) {
  for (size_t j = 0; j < v.terms.size(); ++j) {
    if (v.terms[j].name == name) return static_cast<int>(j) + 1;
  }
  return 0;
}

// rule: if A is a and B is b then U is u and V is v [with 1]
Rule FllRule(const RuleBase& rb, int line, const std::string& text) {
  const std::vector<std::string> w = Words(text);
  Rule r;
  r.line = line;
  r.antecedent.assign(rb.inputs.size(), 0);
  r.consequent.assign(rb.outputs.size(), 0);
  if (w.empty() || w[0] != "if") rb.Fail(line, "expected a rule \"if ... then ...\"");
  size_t k = 1;
  bool then = false;
  for (;;) {
    // VARIABLE is TERM
    if (k + 2 >= w.size()) {
      rb.Fail(line, "expected \"VARIABLE is TERM\" after \"" + w[k - 1] + "\"");
    }
    const std::string& var = w[k];
    if (w[k + 1] != "is") rb.Fail(line, "expected \"" + var + " is TERM\", got \"" + var + " " + w[k + 1] + "\"");
    const std::string& term = w[k + 2];
    if (term == "very" || term == "somewhat" || term == "seldom" || term == "extremely" || term == "not" || term == "any") {
      rb.Fail(line, "the hedge \"" + term + "\" is not representable (memberships are used as they are)");
    }
    if (!then) {
      const int i = FindByName(rb.inputs, var);
      if (i < 0) rb.Fail(line, "no input variable " + var);
      const int j = FindTerm(rb.inputs[i], term);
      if (j == 0) rb.Fail(line, "input " + var + " has no term " + term);
      if (r.antecedent[i]) rb.Fail(line, "input " + var + " appears twice in the rule");
      r.antecedent[i] = j;
    } else {
      const int o = FindByName(rb.outputs, var);
      if (o < 0) rb.Fail(line, "no output variable " + var);
      const int j = FindTerm(rb.outputs[o], term);
      if (j == 0) rb.Fail(line, "output " + var + " has no term " + term);
      if (r.consequent[o]) rb.Fail(line, "output " + var + " appears twice in the rule");
      r.consequent[o] = j;
    }
    k += 3;
    if (k == w.size()) break;
    const std::string& joint = w[k];
    if (joint == "with" && then) {
      double weight;
      if (k + 2 != w.size() || !ParseNumber(w[k + 1], &weight) || weight != 1.0) {
        rb.Fail(line, "expected rule weight 1 (\"with 1.0\"), got \"" + text.substr(text.find("with")) + "\"");
      }
      break;
    }
    if (joint == "or") rb.Fail(line, "\"or\" is not representable (rules are products of their memberships)");
    if (joint == "then" && !then) {
      then = true;
    } else if (joint != "and") {
      rb.Fail(line, "expected \"and\", \"then\" or \"with\", got \"" + joint + "\"");
    }
    ++k;
  }
  if (!then) rb.Fail(line, "expected \"then\" in the rule");
  return r;
}

// What a .fll parse carries from line to line: the rule base so far, the part
// it is in, and the rules as written with the conjunction of their block
// (read once every variable is known).
struct FllParse {
  RuleBase rb;
  enum class Section { kNone, kEngine, kInput, kOutput, kRules } section = Section::kNone;
  Variable* var = nullptr;           // the variable being read
  std::string conjunction = "none";  // of the current rule block
  int conjunction_line = 0;
  std::vector<std::pair<int, std::string>> rule_lines, rule_conjunctions;
};

// InputVariable: NAME or OutputVariable: NAME, a new name before the rules.
void BeginFllVariable(FllParse* p, int line, const std::string& key, const std::string& value) {
  RuleBase& rb = p->rb;
  if (!p->rule_lines.empty()) rb.Fail(line, "variables after the rules");
  const bool out = key[0] == 'O';
  auto& vars = out ? rb.outputs : rb.inputs;
  if (value.empty() || value.find_first_of(" \t") != std::string::npos) rb.Fail(line, "expected a variable name");
  if (FindByName(rb.inputs, value) >= 0 || FindByName(rb.outputs, value) >= 0) rb.Fail(line, "a second variable " + value);
  vars.push_back(Variable{value, {}, line});
  p->var = &vars.back();
  p->section = out ? FllParse::Section::kOutput : FllParse::Section::kInput;
}

// RuleBlock: a new block of rules, its conjunction "none" until given.
void BeginFllRuleBlock(FllParse* p, int line) {
  p->section = FllParse::Section::kRules;
  if (p->rb.rules_line == 0) p->rb.rules_line = line;
  p->conjunction = "none";
  p->conjunction_line = line;
}

// A key any part may have: description (ignored) and enabled (true, but in
// the Engine). False for another key.
bool ReadFllPartKey(const FllParse& p, int line, const std::string& key, const std::string& value) {
  if (key == "description") {
  } else if (key == "enabled") {
    if (p.section == FllParse::Section::kEngine || value != "true") {
      p.rb.Fail(line, "expected \"enabled: true\" of a variable or rule block (a disabled part is not representable)");
    }
  } else {
    return false;
  }
  return true;
}

// A key of a variable: its range, locks, an output's aggregation, default and
// defuzzifier, and its terms. False for another key.
bool ReadFllVariableKey(FllParse* p, int line, const std::string& key, const std::string& value) {
  const RuleBase& rb = p->rb;
  const bool in_var = p->section == FllParse::Section::kInput || p->section == FllParse::Section::kOutput;
  const bool out = p->section == FllParse::Section::kOutput;
  if (key == "range") {
    if (!in_var) rb.Fail(line, "range outside a variable");
    const std::vector<std::string> w = Words(value);
    double a, b;
    if (w.size() != 2 || !ParseNumber(w[0], &a) || !ParseNumber(w[1], &b)) rb.Fail(line, "range: expected two numbers");
  } else if (key == "lock-range" || key == "lock-valid") {
    if (!in_var || value != "false") {
      rb.Fail(line, key + ": expected false (values clipped to the range are not representable)");
    }
  } else if (key == "aggregation" || key == "default" || key == "lock-previous") {
    // Not used by a weighted average of constants over firing rules.
    if (!out) rb.Fail(line, key + " outside an output variable");
  } else if (key == "defuzzifier") {
    const std::vector<std::string> w = Words(value);
    if (!out || w.empty() || w[0] != "WeightedAverage" || (w.size() == 2 && w[1] != "TakagiSugeno" && w[1] != "Automatic") ||
        w.size() > 2) {
      rb.Fail(line, "defuzzifier: expected WeightedAverage (TakagiSugeno), got " + value);
    }
  } else if (key == "term") {
    if (!in_var) rb.Fail(line, "term outside a variable");
    const Term t = FllTerm(rb, line, value, out);
    if (FindTerm(*p->var, t.name)) rb.Fail(line, "a second term " + t.name + " of " + p->var->name);
    p->var->terms.push_back(t);
  } else {
    return false;
  }
  return true;
}

// A key of a rule block: its conjunction (AlgebraicProduct or none),
// disjunction, implication, activation (General) and rules, kept with the
// block's conjunction. False for another key.
bool ReadFllRuleBlockKey(FllParse* p, int line, const std::string& key, const std::string& value) {
  const RuleBase& rb = p->rb;
  const bool in_rules = p->section == FllParse::Section::kRules;
  if (key == "conjunction") {
    if (!in_rules) rb.Fail(line, "conjunction outside a RuleBlock");
    p->conjunction = value;
    p->conjunction_line = line;
    if (value != "AlgebraicProduct" && value != "none") {
      rb.Fail(line, "conjunction: expected AlgebraicProduct (rules are products of their memberships), got " + value);
    }
  } else if (key == "disjunction" || key == "implication") {
    if (!in_rules) rb.Fail(line, key + " outside a RuleBlock");
  } else if (key == "activation") {
    if (!in_rules) rb.Fail(line, "activation outside a RuleBlock");
    if (value != "General") rb.Fail(line, "activation: expected General (every rule fires), got " + value);
  } else if (key == "rule") {
    if (!in_rules) rb.Fail(line, "rule outside a RuleBlock");
    p->rule_lines.push_back({line, value});
    p->rule_conjunctions.push_back({p->conjunction_line, p->conjunction});
  } else {
    return false;
  }
  return true;
}

// A "key: value" line: a part that begins (Engine, a variable, a rule block)
// or a key of the part it is in.
void ReadFllLine(FllParse* p, int line, const std::string& l) {
  std::string key, value;
  if (!FllKeyValue(l, &key, &value)) p->rb.Fail(line, "expected \"key: value\"");
  if (key == "Engine") {
    p->section = FllParse::Section::kEngine;
  } else if (key == "InputVariable" || key == "OutputVariable") {
    BeginFllVariable(p, line, key, value);
  } else if (key == "RuleBlock") {
    BeginFllRuleBlock(p, line);
  } else if (p->section == FllParse::Section::kNone) {
    p->rb.Fail(line, "expected Engine, InputVariable, OutputVariable or RuleBlock, got " + key);
  } else if (!ReadFllPartKey(*p, line, key, value) && !ReadFllVariableKey(p, line, key, value) &&
             !ReadFllRuleBlockKey(p, line, key, value)) {
    p->rb.Fail(line, "unknown key " + key);
  }
}

// The rules as written, now that every variable is known; one with "and"
// needs its block's conjunction to be AlgebraicProduct.
void ReadFllRules(FllParse* p) {
  RuleBase& rb = p->rb;
  for (size_t k = 0; k < p->rule_lines.size(); ++k) {
    rb.rules.push_back(FllRule(rb, p->rule_lines[k].first, p->rule_lines[k].second));
    if (InputsInRule(rb.rules.back().antecedent) > 1 && p->rule_conjunctions[k].second != "AlgebraicProduct") {
      rb.Fail(p->rule_conjunctions[k].first, "conjunction: expected AlgebraicProduct for the rules with \"and\" (line " +
                                                 std::to_string(p->rule_lines[k].first) + "), got " + p->rule_conjunctions[k].second);
    }
  }
}

}  // namespace

std::string FuzzySnapshotFileName(double t) {
  char b[64];
  std::snprintf(b, sizeof b, "fuzzy_t%.9g.json", t);
  return b;
}

void WriteFuzzySnapshot(const FuzzySnapshot& s, const std::string& path) {
  WriteFileAtomic(path, WriteFields(s).dump(2) + "\n");
}

FuzzySnapshot ReadFuzzySnapshot(const std::string& path) {
  const JsonFile f = ReadJsonFile(path);
  FuzzySnapshot s;
  ReadFields(JsonReader(f.json, path, ""), &s);
  CheckedAt(path, "", [&] { s.Resolve(); });
  return s;
}

std::string FisText(const FuzzySnapshot& s) {
  const int n = s.inputs, m = s.fuzzy.count, rules = s.num_rules();
  const bool grid = s.fuzzy.structure == FuzzyStructure::kGrid;
  std::ostringstream o;
  o << "[System]\nName='" << s.controller << "'\nType='sugeno'\nVersion=2.0\nNumInputs=" << n << "\nNumOutputs=" << n
    << "\nNumRules=" << (grid ? rules : n * m)
    << "\nAndMethod='prod'\nOrMethod='probor'\nImpMethod='prod'\nAggMethod='sum'\nDefuzzMethod='wtaver'\n";
  for (int i = 0; i < n; ++i) {
    const auto& c = s.fuzzy.centers[i];
    const auto& w = s.fuzzy.widths[i];
    const double margin = InputMargin(s, i);
    o << "\n[Input" << i + 1 << "]\nName='s" << i + 1 << "'\nRange=[" << Text(c.front() - margin) << " "
      << Text(c.back() + margin) << "]\nNumMFs=" << m << "\n";
    for (int j = 0; j < m; ++j) {
      o << "MF" << j + 1 << "='m" << j + 1 << "':";
      if (s.fuzzy.membership == MembershipType::kGaussian) {
        o << "'gaussmf',[" << Text(w[j]) << " " << Text(c[j]) << "]\n";
      } else if (j == 0) {
        o << "'trapmf',[-inf " << Text(c[j] - w[j]) << " " << Text(c[j]) << " " << Text(c[j] + w[j]) << "]\n";
      } else if (j == m - 1) {
        o << "'trapmf',[" << Text(c[j] - w[j]) << " " << Text(c[j]) << " " << Text(c[j] + w[j]) << " inf]\n";
      } else {
        o << "'trimf',[" << Text(c[j] - w[j]) << " " << Text(c[j]) << " " << Text(c[j] + w[j]) << "]\n";
      }
    }
  }
  // One constant per rule and output: W(k, i) is term k of output i.
  for (int i = 0; i < n; ++i) {
    const auto [lo, hi] = OutputRange(s, i);
    o << "\n[Output" << i + 1 << "]\nName='u" << i + 1 << "'\nRange=[" << Text(lo) << " " << Text(hi) << "]\nNumMFs="
      << rules << "\n";
    for (int k = 0; k < rules; ++k) o << "MF" << k + 1 << "='r" << k + 1 << "':'constant',[" << Text(s.W[k][i]) << "]\n";
  }
  o << "\n[Rules]\n";
  auto row = [&](const std::vector<int>& a, const std::vector<int>& c) {
    for (int i = 0; i < n; ++i) o << (i ? " " : "") << a[i];
    o << ",";
    for (int i = 0; i < n; ++i) o << " " << c[i];
    o << " (1) : 1\n";
  };
  if (grid) {
    for (int k = 0; k < rules; ++k) row(GridIndices(k, n, m), std::vector<int>(n, k + 1));
  } else {
    for (int i = 0; i < n; ++i) {
      for (int j = 0; j < m; ++j) {
        std::vector<int> a(n, 0), c(n, 0);
        a[i] = j + 1;
        c[i] = j + 1;
        row(a, c);
      }
    }
  }
  return o.str();
}

std::string FllText(const FuzzySnapshot& s) {
  const int n = s.inputs, m = s.fuzzy.count, rules = s.num_rules();
  const bool grid = s.fuzzy.structure == FuzzyStructure::kGrid;
  std::ostringstream o;
  o << "Engine: " << s.controller << "\n  description: the fuzzy system of " << s.controller << " at t = " << Text(s.t)
    << " s: inputs s* [rad/s], outputs the fuzzy torques [N m]\n";
  for (int i = 0; i < n; ++i) {
    const auto& c = s.fuzzy.centers[i];
    const auto& w = s.fuzzy.widths[i];
    const double margin = InputMargin(s, i);
    o << "InputVariable: s" << i + 1 << "\n  enabled: true\n  range: " << Text(c.front() - margin) << " "
      << Text(c.back() + margin) << "\n  lock-range: false\n";
    for (int j = 0; j < m; ++j) {
      o << "  term: m" << j + 1 << " ";
      if (s.fuzzy.membership == MembershipType::kGaussian) {
        o << "Gaussian " << Text(c[j]) << " " << Text(w[j]) << "\n";
      } else if (j == 0) {
        o << "Ramp " << Text(c[j] + w[j]) << " " << Text(c[j]) << "\n";
      } else if (j == m - 1) {
        o << "Ramp " << Text(c[j] - w[j]) << " " << Text(c[j]) << "\n";
      } else {
        o << "Triangle " << Text(c[j] - w[j]) << " " << Text(c[j]) << " " << Text(c[j] + w[j]) << "\n";
      }
    }
  }
  for (int i = 0; i < n; ++i) {
    const auto [lo, hi] = OutputRange(s, i);
    o << "OutputVariable: u" << i + 1 << "\n  enabled: true\n  range: " << Text(lo) << " " << Text(hi)
      << "\n  lock-range: false\n  aggregation: none\n  defuzzifier: WeightedAverage TakagiSugeno\n  default: nan\n"
         "  lock-previous: false\n";
    for (int k = 0; k < rules; ++k) o << "  term: r" << k + 1 << " Constant " << Text(s.W[k][i]) << "\n";
  }
  o << "RuleBlock: rules\n  enabled: true\n  conjunction: AlgebraicProduct\n  disjunction: none\n  implication: none\n"
       "  activation: General\n";
  if (grid) {
    for (int k = 0; k < rules; ++k) {
      const std::vector<int> a = GridIndices(k, n, m);
      o << "  rule: if";
      for (int i = 0; i < n; ++i) o << (i ? " and" : "") << " s" << i + 1 << " is m" << a[i];
      o << " then";
      for (int i = 0; i < n; ++i) o << (i ? " and" : "") << " u" << i + 1 << " is r" << k + 1;
      o << "\n";
    }
  } else {
    for (int i = 0; i < n; ++i) {
      for (int j = 0; j < m; ++j) o << "  rule: if s" << i + 1 << " is m" << j + 1 << " then u" << i + 1 << " is r" << j + 1 << "\n";
    }
  }
  return o.str();
}

FuzzySnapshot ParseFis(const std::string& text, const std::string& file) {
  FisParse p;
  p.rb.file = file;
  ForEachLine(text, "%#", [&](int line, const std::string& l) {
    if (l.front() == '[' && l.back() == ']' && l.find('=') == std::string::npos) {
      BeginFisSection(&p, line, l.substr(1, l.size() - 2));
    } else {
      ReadFisLine(&p, line, l);
    }
  });
  CheckFisCounts(p);
  return MakeSnapshot(p.rb);
}

FuzzySnapshot ParseFll(const std::string& text, const std::string& file) {
  FllParse p;
  p.rb.file = file;
  ForEachLine(text, "#", [&](int line, const std::string& l) { ReadFllLine(&p, line, l); });
  if (p.rb.inputs.empty()) p.rb.Fail(0, "no InputVariable");
  ReadFllRules(&p);
  return MakeSnapshot(p.rb);
}

FuzzyFileFormat FuzzyFileFormatOf(const std::string& flag, const std::string& path) {
  const std::string ext = std::filesystem::path(path).extension().string();
  if (ext == ".fis") return FuzzyFileFormat::kFis;
  if (ext == ".fll") return FuzzyFileFormat::kFll;
  throw ConfigError(flag + ": expected a .fis or .fll file, got " + (path.empty() ? "nothing" : "\"" + path + "\""));
}

FuzzySnapshot ReadFuzzyFile(const std::string& flag, const std::string& path) {
  const FuzzyFileFormat format = FuzzyFileFormatOf(flag, path);
  const std::string text = ReadTextFile(path, "fuzzy system file", kMaxFuzzyFileBytes);
  return format == FuzzyFileFormat::kFis ? ParseFis(text, path) : ParseFll(text, path);
}

FuzzyEvaluator::FuzzyEvaluator(const FuzzySnapshot& s)
    : system_(s.fuzzy, s.inputs), W_(s.num_rules(), s.inputs), phi_(s.num_rules()) {
  for (int k = 0; k < s.num_rules(); ++k) {
    for (int i = 0; i < s.inputs; ++i) W_(k, i) = s.W[k][i];
  }
}

void FuzzyEvaluator::Evaluate(const double* s, double* u) const { system_.CalcOutputs(s, W_, phi_.data(), u); }

void ApplyFuzzyImport(const std::string& base_file, const std::string& at, const nlohmann::json& given,
                      int num_joints, FuzzyOptions* fuzzy) {
  if (fuzzy->import.empty()) return;
  const FuzzyOptions& o = *fuzzy;
  for (const std::string& key : {FieldName(o, o.membership), FieldName(o, o.structure), FieldName(o, o.count),
                                 FieldName(o, o.range), FieldName(o, o.centers), FieldName(o, o.widths),
                                 FieldName(o, o.initial_weights)}) {
    if (given.is_object() && given.contains(key)) {
      throw ConfigError(base_file, FieldError::JoinPath(at, key), "given beside `import`, which sets it");
    }
  }
  std::filesystem::path path(fuzzy->import);
  if (path.is_relative()) path = std::filesystem::path(base_file).parent_path() / path;
  FuzzySnapshot s;
  try {
    s = ReadFuzzyFile(FieldError::JoinPath(at, "import"), path.string());
  } catch (const ConfigError& e) {
    throw ConfigError(base_file, FieldError::JoinPath(at, "import"), e.what());
  }
  if (s.inputs != num_joints) {
    throw ConfigError(base_file, FieldError::JoinPath(at, "import"),
                      path.string() + " has " + std::to_string(s.inputs) + " inputs, the robot " +
                          std::to_string(num_joints) + " joints");
  }
  FuzzyOptions f = s.fuzzy;
  f.inputs = fuzzy->inputs;
  f.initial_weights = s.W;
  f.import.clear();
  *fuzzy = f;
}

}  // namespace fassmc
