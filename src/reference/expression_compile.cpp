// Compilation of an expression reference: muparser checks the syntax (it knows columns),
// GiNaC parses and differentiates, and the derivative trees become a straight-line program.
#include <ginac/ginac.h>
#include <muParser.h>

#include <algorithm>
#include <cctype>
#include <cstdint>
#include <cstdlib>
#include <cstring>
#include <cmath>
#include <map>
#include <mutex>
#include <set>
#include <sstream>

#include "expression_ops.hpp"
#include "nhtrack/core/error.hpp"
#include "nhtrack/io/scenario_io.hpp"
#include "nhtrack/reference/expression.hpp"

namespace nhtrack {
namespace {

const std::vector<std::string> kFunctions = {"sin",  "cos",   "tan",  "exp",  "log", "sqrt",
                                             "atan", "atan2", "sinh", "cosh", "tanh"};
const std::set<std::string> kReserved = {"t", "pi", "I", "Pi", "Euler", "Catalan"};

// Limits (docs/scenarios.md): the text, its nesting, and the size of each derivative tree
constexpr std::size_t kMaxChars = 2000;
constexpr int kMaxDepth = 64;
constexpr std::size_t kMaxTreeNodes = 20000;

// text with control characters shown as \xNN, so that a message prints whole
std::string printable(const std::string& s) {
  std::string out;
  for (char c : s) {
    const unsigned char u = static_cast<unsigned char>(c);
    if (u >= 0x20 && u != 0x7f) {
      out += c;
      continue;
    }
    static const char* hex = "0123456789abcdef";
    out += std::string("\\x") + hex[u >> 4] + hex[u & 15];
  }
  return out;
}

// GiNaC shares reference-counted globals between expressions: one thread at a time
std::mutex& ginac_mutex() {
  static std::mutex m;
  return m;
}

std::string names_list(const ExpressionSpec& spec) {
  std::string s = "the variable is t, the constant pi";
  if (spec.parameters.empty()) return s + ", and there are no parameters";
  s += ", the parameters";
  for (std::size_t i = 0; i < spec.parameters.size(); ++i)
    s += (i ? ", " : " ") + spec.parameters[i].first;
  return s;
}

// muparser's message without its own "at position N"
std::string strip_position(std::string m) {
  for (const char* tail : {" found at position", " at expression position", " at position"}) {
    const auto p = m.find(tail);
    if (p != std::string::npos) m = m.substr(0, p);
  }
  while (!m.empty() && (m.back() == '.' || m.back() == ' ')) m.pop_back();
  if (!m.empty()) m[0] = static_cast<char>(std::tolower(static_cast<unsigned char>(m[0])));
  return m;
}

double mu_id(double a) { return a; }
double mu_neg(double a) { return -a; }
double mu_sin(double a) { return std::sin(a); }
double mu_cos(double a) { return std::cos(a); }
double mu_tan(double a) { return std::tan(a); }
double mu_exp(double a) { return std::exp(a); }
double mu_log(double a) { return std::log(a); }
double mu_sqrt(double a) { return std::sqrt(a); }
double mu_atan(double a) { return std::atan(a); }
double mu_sinh(double a) { return std::sinh(a); }
double mu_cosh(double a) { return std::cosh(a); }
double mu_tanh(double a) { return std::tanh(a); }
double mu_atan2(double y, double x) { return std::atan2(y, x); }

// A muparser reading of one string with exactly the allowed names.
class MuReader {
 public:
  MuReader(const ExpressionSpec& spec, const std::string& text) {
    p_.ClearFun();
    p_.ClearConst();
    p_.ClearPostfixOprt();
    p_.ClearInfixOprt();
    p_.DefineInfixOprt("-", mu_neg);
    p_.DefineInfixOprt("+", mu_id);
    p_.DefineVar("t", &t_);
    p_.DefineConst("pi", kPi);
    for (const auto& [name, value] : spec.parameters) p_.DefineConst(name, value);
    p_.DefineFun("sin", mu_sin);
    p_.DefineFun("cos", mu_cos);
    p_.DefineFun("tan", mu_tan);
    p_.DefineFun("exp", mu_exp);
    p_.DefineFun("log", mu_log);
    p_.DefineFun("sqrt", mu_sqrt);
    p_.DefineFun("atan", mu_atan);
    p_.DefineFun("sinh", mu_sinh);
    p_.DefineFun("cosh", mu_cosh);
    p_.DefineFun("tanh", mu_tanh);
    p_.DefineFun("atan2", mu_atan2);
    p_.SetExpr(text);
  }
  double at(double t) {
    t_ = t;
    return p_.Eval();
  }
  int results() const { return p_.GetNumResults(); }

 private:
  mu::Parser p_;
  double t_ = 0.0;
};

// Throws InvalidInput at the first character muparser or our character set rejects.
void check_syntax(const ExpressionSpec& spec, const std::string& text, const std::string& field) {
  if (text.find_first_not_of(" \t") == std::string::npos)
    throw InvalidInput(field, "\"" + text + "\"", "must be an expression in t (e.g. 2*sin(t/2))");
  for (std::size_t i = 0; i < text.size(); ++i) {
    const unsigned char c = static_cast<unsigned char>(text[i]);
    if (std::isalnum(c) || std::string_view("_. \t+-*/^(),").find(text[i]) != std::string::npos)
      continue;
    throw InvalidInput(field, text,
                       "character '" + printable(std::string(1, text[i])) + "' at column " +
                           std::to_string(i + 1) +
                           " is not allowed (operators: + - * / ^ and parentheses)");
  }
  try {
    MuReader mu(spec, text);
    (void)mu.at(0.5);
    if (mu.results() != 1)
      throw InvalidInput(field, text,
                         "must be one expression (a comma outside atan2(y, x) separates " +
                             std::to_string(mu.results()) + ")");
  } catch (const mu::Parser::exception_type& e) {
    // muparser's 0-based position; past the end means "at the end"
    const int col =
        e.GetPos() < 0 ? 1 : std::min(e.GetPos() + 1, static_cast<int>(text.size()) + 1);
    if (e.GetCode() == mu::ecUNASSIGNABLE_TOKEN) {
      const std::string tok = e.GetToken();
      const auto after =
          text.find_first_not_of(" \t", static_cast<std::size_t>(col - 1) + tok.size());
      const bool call = after != std::string::npos && text[after] == '(';
      std::vector<std::string> names = kFunctions;
      if (!call) {
        names = {"t", "pi"};
        for (const auto& [n, v] : spec.parameters) names.push_back(n);
      }
      std::string rule = std::string(call ? "unknown function '" : "unknown name '") + tok +
                         "' at column " + std::to_string(col);
      const std::string near = nearest(tok, names);
      if (!near.empty())
        rule += " (did you mean '" + near + "'?)";
      else if (call) {
        rule += "; the functions are";
        for (std::size_t i = 0; i < kFunctions.size(); ++i)
          rule += (i ? ", " : " ") + kFunctions[i];
      } else {
        rule += "; " + names_list(spec);
      }
      throw InvalidInput(field, text, rule);
    }
    throw InvalidInput(
        field, text,
        "syntax error at column " + std::to_string(col) + ": " + strip_position(e.GetMsg()));
  }
}

void check_parameters(const ExpressionSpec& spec, const std::string& field) {
  std::set<std::string> seen;
  for (const auto& [name, value] : spec.parameters) {
    const std::string f = field + ".parameters." + name;
    bool ident =
        !name.empty() && (std::isalpha(static_cast<unsigned char>(name[0])) || name[0] == '_');
    for (char c : name) ident = ident && (std::isalnum(static_cast<unsigned char>(c)) || c == '_');
    if (!ident)
      throw InvalidInput(
          f, name, "a parameter name must be letters, digits and _, not starting with a digit");
    if (kReserved.count(name) ||
        std::find(kFunctions.begin(), kFunctions.end(), name) != kFunctions.end())
      throw InvalidInput(f, name,
                         "is a reserved name (t, pi, I, Pi, Euler, Catalan or a function)");
    if (!std::isfinite(value)) throw InvalidInput(f, format_number(value), "must be finite");
    if (!seen.insert(name).second) throw InvalidInput(f, name, "duplicate parameter");
  }
}

// GiNaC's first line, without its "parse error at line 0, column 0" preamble
std::string ginac_message(const std::exception& e) {
  std::string m = e.what();
  const auto nl = m.find('\n');
  if (nl != std::string::npos) m = m.substr(0, nl);
  const auto colon = m.find("column 0: ");
  if (colon != std::string::npos) m = m.substr(colon + 10);
  return m;
}

// A canonical key of a GiNaC expression: a 64-bit hash built from the printed leaves (numbers,
// names) and the keys of the operands, sorted for sums and products. GiNaC orders operands by
// hashes of type addresses (ASLR), so any order taken from GiNaC would differ between two
// processes; this one does not.
class CanonicalKeys {
 public:
  std::uint64_t key(const GiNaC::ex& e) {
    auto it = memo_.find(e);
    if (it != memo_.end()) return it->second;
    std::uint64_t h;
    if (GiNaC::is_a<GiNaC::numeric>(e) || GiNaC::is_a<GiNaC::symbol>(e) ||
        GiNaC::is_a<GiNaC::constant>(e)) {
      std::ostringstream s;
      s << (GiNaC::is_a<GiNaC::numeric>(e) ? "n" : "s") << e;
      h = mix(kSeed, s.str());
    } else {
      const bool commutative = GiNaC::is_a<GiNaC::add>(e) || GiNaC::is_a<GiNaC::mul>(e);
      std::string head = GiNaC::is_a<GiNaC::add>(e)     ? "+"
                         : GiNaC::is_a<GiNaC::mul>(e)   ? "*"
                         : GiNaC::is_a<GiNaC::power>(e) ? "^"
                         : GiNaC::is_a<GiNaC::function>(e)
                             ? GiNaC::ex_to<GiNaC::function>(e).get_name()
                             : "?";
      std::vector<std::uint64_t> parts;
      for (std::size_t i = 0; i < e.nops(); ++i) parts.push_back(key(e.op(i)));
      if (commutative) std::sort(parts.begin(), parts.end());
      h = mix(kSeed, head);
      for (std::uint64_t p : parts) h = mix(h, p);
    }
    memo_.emplace(e, h);
    return h;
  }
  // the operands of e in key order
  std::vector<GiNaC::ex> sorted_ops(const GiNaC::ex& e) {
    std::vector<std::pair<std::uint64_t, GiNaC::ex>> v;
    for (std::size_t i = 0; i < e.nops(); ++i) v.emplace_back(key(e.op(i)), e.op(i));
    std::stable_sort(v.begin(), v.end(),
                     [](const auto& a, const auto& b) { return a.first < b.first; });
    std::vector<GiNaC::ex> out;
    for (auto& p : v) out.push_back(p.second);
    return out;
  }
  static std::string text(const GiNaC::ex& e) {
    std::ostringstream s;
    s << e;
    return s.str();
  }

 private:
  static constexpr std::uint64_t kSeed = 0xcbf29ce484222325ull;
  // FNV-1a over the bytes, then a splitmix finaliser
  static std::uint64_t mix(std::uint64_t h, const std::string& s) {
    for (unsigned char c : s) h = (h ^ c) * 0x100000001b3ull;
    return finish(h);
  }
  static std::uint64_t mix(std::uint64_t h, std::uint64_t x) { return finish(h ^ (x + 0x9e3779b97f4a7c15ull + (h << 6) + (h >> 2))); }
  static std::uint64_t finish(std::uint64_t z) {
    z = (z ^ (z >> 30)) * 0xbf58476d1ce4e5b9ull;
    z = (z ^ (z >> 27)) * 0x94d049bb133111ebull;
    return z ^ (z >> 31);
  }
  std::map<GiNaC::ex, std::uint64_t, GiNaC::ex_is_less> memo_;
};

// The value of an expression free of t (numbers, pi, parameter and literal symbols), in
// double, its operands taken in key order
double constant_value(const GiNaC::ex& e, const std::map<std::string, double>& values,
                      CanonicalKeys& keys) {
  using namespace GiNaC;
  if (is_a<numeric>(e) || is_a<GiNaC::constant>(e)) {
    const ex v = e.evalf();
    if (!is_a<numeric>(v) || !ex_to<numeric>(v).is_real())
      throw std::invalid_argument("not a real number");
    return ex_to<numeric>(v).to_double();
  }
  if (is_a<symbol>(e)) {
    auto it = values.find(ex_to<symbol>(e).get_name());
    if (it == values.end()) throw std::invalid_argument("unknown symbol " + CanonicalKeys::text(e));
    return it->second;
  }
  if (is_a<add>(e) || is_a<mul>(e)) {
    const bool sum = is_a<add>(e);
    double acc = sum ? 0.0 : 1.0;
    for (const ex& o : keys.sorted_ops(e)) {
      const double x = constant_value(o, values, keys);
      acc = sum ? acc + x : acc * x;
    }
    return acc;
  }
  if (is_a<GiNaC::power>(e))
    return std::pow(constant_value(e.op(0), values, keys), constant_value(e.op(1), values, keys));
  if (is_a<function>(e)) {
    const std::string name = ex_to<function>(e).get_name();
    const double a = constant_value(e.op(0), values, keys);
    if (name == "atan2" && e.nops() == 2) return std::atan2(a, constant_value(e.op(1), values, keys));
    if (name == "sin") return std::sin(a);
    if (name == "cos") return std::cos(a);
    if (name == "tan") return std::tan(a);
    if (name == "exp") return std::exp(a);
    if (name == "log") return std::log(a);
    if (name == "atan") return std::atan(a);
    if (name == "sinh") return std::sinh(a);
    if (name == "cosh") return std::cosh(a);
    if (name == "tanh") return std::tanh(a);
    throw std::invalid_argument("unsupported function " + name);
  }
  throw std::invalid_argument("unsupported term " + CanonicalKeys::text(e));
}

// Exponents free of t that are small integers or halves become exact numbers, so that GiNaC
// differentiates t^2 as 2 t (and its third derivative is 0), not as c t^(c-1).
class ExactExponents : public GiNaC::map_function {
 public:
  ExactExponents(const GiNaC::symbol& t, const std::map<std::string, double>& values,
                 CanonicalKeys& keys)
      : t_(t), values_(values), keys_(keys) {}
  GiNaC::ex operator()(const GiNaC::ex& e) override {
    if (!e.has(t_)) return e;
    if (GiNaC::is_a<GiNaC::power>(e) && !e.op(1).has(t_)) {
      const double v = constant_value(e.op(1), values_, keys_);
      if (std::isfinite(v) && std::abs(v) <= 64.0 && std::floor(2.0 * v) == 2.0 * v)
        return GiNaC::pow((*this)(e.op(0)),
                          GiNaC::numeric(static_cast<long>(2.0 * v), 2));
    }
    return e.map(*this);
  }

 private:
  const GiNaC::symbol& t_;
  const std::map<std::string, double>& values_;
  CanonicalKeys& keys_;
};

// GiNaC tree -> straight-line program, one register per distinct subexpression. Operands of
// sums and products are emitted in canonical key order, and every subexpression free of t is
// folded into one constant, so the program is the same in every process.
class TreeCompiler {
 public:
  TreeCompiler(const GiNaC::symbol& t, const std::map<std::string, double>& values,
               CanonicalKeys& keys, std::vector<ExpressionCurve::Instr>& code)
      : t_(t), values_(values), keys_(keys), code_(code) {}

  int node(const GiNaC::ex& e) {
    auto it = memo_.find(e);
    if (it != memo_.end()) return it->second;
    const int r = build(e);
    memo_.emplace(e, r);
    return r;
  }

 private:
  int emit(detail::ExprOp op, int a, int b = 0, double c = 0.0) {
    if (code_.size() + 2 >= static_cast<std::size_t>(ExpressionCurve::kMaxRegisters))
      throw std::length_error("more than " + std::to_string(ExpressionCurve::kMaxRegisters - 2) +
                              " operations");
    code_.push_back({static_cast<unsigned char>(op), a, b, c});
    return static_cast<int>(code_.size());  // register index of the result
  }
  int constant(double c) {
    // keyed by the bits, so that -0.0 and 0.0 (and NaN) stay apart
    std::uint64_t bits;
    std::memcpy(&bits, &c, sizeof bits);
    auto it = consts_.find(bits);
    if (it != consts_.end()) return it->second;
    const int r = emit(detail::ExprOp::kConst, 0, 0, c);
    consts_.emplace(bits, r);
    return r;
  }
  double value(const GiNaC::ex& e) { return constant_value(e, values_, keys_); }
  // r^k for an integer k >= 1 by repeated squaring
  int power_int(int r, long k) {
    int acc = -1;
    int sq = r;
    while (k > 0) {
      if (k & 1) acc = acc < 0 ? sq : emit(detail::ExprOp::kMul, acc, sq);
      k >>= 1;
      if (k > 0) sq = emit(detail::ExprOp::kMul, sq, sq);
    }
    return acc;
  }
  int emit_power(const GiNaC::ex& base, const GiNaC::ex& expo) {
    if (!GiNaC::is_a<GiNaC::numeric>(expo)) {
      if (!expo.has(t_)) return emit(detail::ExprOp::kPowC, node(base), 0, value(expo));
      return emit(detail::ExprOp::kPow, node(base), node(expo));
    }
    const GiNaC::numeric n = GiNaC::ex_to<GiNaC::numeric>(expo);
    if (n.is_rational() && (n.denom() == 1 || n.denom() == 2) && GiNaC::abs(n.numer()) <= 64) {
      int b = node(base);
      if (n.denom() == 2) b = emit(detail::ExprOp::kSqrt, b);
      const long k = GiNaC::abs(n.numer()).to_long();
      const int p = power_int(b, k);
      return n.is_negative() ? emit(detail::ExprOp::kRecip, p) : p;
    }
    return emit(detail::ExprOp::kPowC, node(base), 0, value(expo));
  }
  int build(const GiNaC::ex& e) {
    using namespace GiNaC;
    if (e.is_equal(t_)) return 0;
    if (!e.has(t_)) return constant(value(e));
    if (is_a<add>(e)) {
      int r = -1;
      double c = 0.0;
      for (const ex& o : keys_.sorted_ops(e)) {
        if (!o.has(t_)) {
          c += value(o);
          continue;
        }
        const int x = node(o);
        r = r < 0 ? x : emit(detail::ExprOp::kAdd, r, x);
      }
      return c != 0.0 ? emit(detail::ExprOp::kAddC, r, 0, c) : r;
    }
    if (is_a<mul>(e)) {
      // numerator / denominator, then the factor free of t
      int num = -1, den = -1;
      double c = 1.0;
      for (const ex& f : keys_.sorted_ops(e)) {
        if (!f.has(t_)) {
          c *= value(f);
          continue;
        }
        if (is_a<GiNaC::power>(f) && is_a<numeric>(f.op(1)) &&
            ex_to<numeric>(f.op(1)).is_negative()) {
          const int x = emit_power(f.op(0), -f.op(1));
          den = den < 0 ? x : emit(detail::ExprOp::kMul, den, x);
          continue;
        }
        const int x = node(f);
        num = num < 0 ? x : emit(detail::ExprOp::kMul, num, x);
      }
      int r;
      if (num < 0)
        r = emit(detail::ExprOp::kRecip, den);
      else
        r = den < 0 ? num : emit(detail::ExprOp::kDiv, num, den);
      return c != 1.0 ? emit(detail::ExprOp::kMulC, r, 0, c) : r;
    }
    if (is_a<GiNaC::power>(e)) return emit_power(e.op(0), e.op(1));
    if (is_a<function>(e)) {
      const std::string name = ex_to<function>(e).get_name();
      if (name == "atan2" && e.nops() == 2)
        return emit(detail::ExprOp::kAtan2, node(e.op(0)), node(e.op(1)));
      if ((name == "sin" || name == "cos") && e.nops() == 1) {
        // one sincos for both; each is memoised
        const int a = node(e.op(0));
        const int rs = emit(detail::ExprOp::kSinCos, a);
        emit(detail::ExprOp::kNop, 0);
        memo_.emplace(GiNaC::sin(e.op(0)), rs);
        memo_.emplace(GiNaC::cos(e.op(0)), rs + 1);
        return name == "sin" ? rs : rs + 1;
      }
      static const std::map<std::string, detail::ExprOp> unary = {
          {"tan", detail::ExprOp::kTan},   {"exp", detail::ExprOp::kExp},
          {"log", detail::ExprOp::kLog},   {"atan", detail::ExprOp::kAtan},
          {"sinh", detail::ExprOp::kSinh}, {"cosh", detail::ExprOp::kCosh},
          {"tanh", detail::ExprOp::kTanh}};
      auto it = unary.find(name);
      if (it != unary.end() && e.nops() == 1) return emit(it->second, node(e.op(0)));
      throw std::invalid_argument("unsupported function " + name);
    }
    throw std::invalid_argument("unsupported term " + CanonicalKeys::text(e));
  }

  const GiNaC::symbol& t_;
  const std::map<std::string, double>& values_;
  CanonicalKeys& keys_;
  std::vector<ExpressionCurve::Instr>& code_;
  std::map<GiNaC::ex, int, GiNaC::ex_is_less> memo_;
  std::map<std::uint64_t, int> consts_;
};

// Each distinct number literal of text becomes a symbol named prefix + index (its value in
// values, the symbol in tab); returns the text with the literals replaced.
std::string symbolise_literals(const std::string& text, const std::string& prefix,
                               std::map<std::string, double>& values, GiNaC::symtab& tab) {
  std::string out;
  std::size_t i = 0;
  auto word = [&](std::size_t j) {
    const unsigned char c = static_cast<unsigned char>(text[j]);
    return std::isalnum(c) || text[j] == '_';
  };
  auto digit = [&](std::size_t j) {
    return j < text.size() && std::isdigit(static_cast<unsigned char>(text[j]));
  };
  while (i < text.size()) {
    const bool starts = digit(i) || (text[i] == '.' && digit(i + 1));
    if (!starts || (i > 0 && word(i - 1))) {
      out += text[i++];
      continue;
    }
    std::size_t j = i;
    while (digit(j)) ++j;
    if (j < text.size() && text[j] == '.') ++j;
    while (digit(j)) ++j;
    if (j < text.size() && (text[j] == 'e' || text[j] == 'E')) {
      std::size_t k = j + 1;
      if (k < text.size() && (text[k] == '+' || text[k] == '-')) ++k;
      if (digit(k)) {
        j = k;
        while (digit(j)) ++j;
      }
    }
    const double v = std::strtod(text.substr(i, j - i).c_str(), nullptr);
    // one symbol per value (the same number written twice is one symbol)
    std::string name;
    for (const auto& [n, x] : values)
      if (n.rfind(prefix, 0) == 0 && std::memcmp(&x, &v, sizeof v) == 0) name = n;
    if (name.empty()) {
      name = prefix + std::to_string(values.size());
      values[name] = v;
      tab[name] = GiNaC::symbol(name);
    }
    out += name;
    i = j;
  }
  return out;
}

// Limits on the text, checked before any symbolic work (docs/scenarios.md)
void check_text(const std::string& text, const std::string& field) {
  if (text.find('\0') != std::string::npos)
    throw InvalidInput(field, printable(text), "contains a NUL byte; remove it");
  if (text.size() > kMaxChars)
    throw InvalidInput(field, text.substr(0, 40) + "...",
                       "is " + std::to_string(text.size()) + " characters long; at most " +
                           std::to_string(kMaxChars) + " are supported");
  int depth = 0, most = 0;
  for (char c : text) {
    depth += c == '(' ? 1 : c == ')' ? -1 : 0;
    most = std::max(most, depth);
  }
  if (most > kMaxDepth)
    throw InvalidInput(field, text,
                       "nests parentheses " + std::to_string(most) + " deep; at most " +
                           std::to_string(kMaxDepth) + " levels are supported");
}

// the depth of the parsed tree (operators nest without parentheses too: t^t^t)
int tree_depth(const GiNaC::ex& e, int limit) {
  int d = 0;
  for (std::size_t i = 0; i < e.nops() && d <= limit; ++i)
    d = std::max(d, tree_depth(e.op(i), limit - 1));
  return d + 1;
}
void check_depth(const GiNaC::ex& e, const std::string& field, const std::string& text) {
  const int d = tree_depth(e, kMaxDepth + 1);
  if (d > kMaxDepth)
    throw InvalidInput(field, text,
                       "nests operations more than " + std::to_string(kMaxDepth) +
                           " deep; at most " + std::to_string(kMaxDepth) +
                           " levels are supported");
}

// nodes of e counted as a tree (shared subtrees once per use), stopping once past limit
std::size_t tree_size(const GiNaC::ex& e, std::size_t limit) {
  std::size_t n = 1;
  for (std::size_t i = 0; i < e.nops() && n <= limit; ++i) n += tree_size(e.op(i), limit - n);
  return n;
}

const GiNaC::prototype_table& allowed_functions() {
  static const GiNaC::prototype_table table = [] {
    GiNaC::prototype_table out;
    for (const auto& [proto, reader] : GiNaC::get_default_reader())
      if (std::find(kFunctions.begin(), kFunctions.end(), proto.first) != kFunctions.end())
        out.emplace(proto, reader);
    return out;
  }();
  return table;
}

}  // namespace

namespace detail {

// Parses x and y with GiNaC, differentiates them three times and compiles the eight trees.
void compile_expression_program(const ExpressionSpec& spec, const std::string& field,
                                std::vector<ExpressionCurve::Instr>& code, int out[8]) {
  check_parameters(spec, field);
  check_text(spec.x, field + ".x");
  check_text(spec.y, field + ".y");
  check_syntax(spec, spec.x, field + ".x");
  check_syntax(spec, spec.y, field + ".y");
  std::lock_guard<std::mutex> lock(ginac_mutex());
  // parameters and number literals are symbols to GiNaC (values kept here), so that it does
  // no floating-point arithmetic, whose rounding would follow its address-dependent order
  std::map<std::string, double> values;
  GiNaC::symbol t("t");
  GiNaC::symtab tab;
  tab["t"] = t;
  tab["pi"] = GiNaC::Pi;
  for (const auto& [name, value] : spec.parameters) {
    tab[name] = GiNaC::symbol(name);
    values[name] = value;
  }
  std::string prefix = "nhtrackLiteral";
  for (bool clash = true; clash;) {
    clash = false;
    for (const auto& p : spec.parameters) clash = clash || p.first.rfind(prefix, 0) == 0;
    if (clash) prefix += "X";
  }
  CanonicalKeys keys;
  ExactExponents exact(t, values, keys);
  GiNaC::ex trees[8];
  for (int k = 0; k < 2; ++k) {
    const std::string& text = k == 0 ? spec.x : spec.y;
    const std::string f = field + (k == 0 ? ".x" : ".y");
    const std::string symbolic = symbolise_literals(text, prefix, values, tab);
    try {
      GiNaC::parser reader(tab, true, allowed_functions());
      trees[4 * k] = exact(reader(symbolic));
    } catch (const std::exception& e) {
      throw InvalidInput(
          f, text,
          "cannot be read by GiNaC: " + ginac_message(e) + " (add parentheses, e.g. (a^b)^c)");
    }
    check_depth(trees[4 * k], f, text);
    // each derivative is bounded before the next is taken (the work grows with the tree)
    static const char* names[3] = {"the expression", "its first derivative",
                                   "its second derivative"};
    for (int d = 1; d < 4; ++d) {
      if (tree_size(trees[4 * k + d - 1], kMaxTreeNodes + 1) > kMaxTreeNodes)
        throw InvalidInput(f, text,
                           std::string(names[d - 1]) + " has more than " +
                               std::to_string(kMaxTreeNodes) +
                               " terms; at most that many are supported (write a shorter "
                               "expression, or use a samples reference)");
      try {
        trees[4 * k + d] = trees[4 * k + d - 1].diff(t);
      } catch (const std::exception& e) {
        // e.g. a 0^-2 that appears while differentiating (found by fuzz/fuzz_expression)
        throw InvalidInput(f, text, std::string("cannot be differentiated: ") + e.what());
      }
    }
  }
  code.clear();
  TreeCompiler tc(t, values, keys, code);
  const auto too_long = [&] {
    return InvalidInput(field, "x = " + spec.x + ", y = " + spec.y,
                        "x, y and their derivatives need more than " +
                            std::to_string(ExpressionCurve::kMaxRegisters - 2) +
                            " operations; at most that many are supported");
  };
  try {
    for (int k = 0; k < 8; ++k) out[k] = tc.node(trees[k]);
  } catch (const std::length_error&) {
    throw too_long();
  } catch (const std::exception& e) {
    throw InvalidInput(field + (code.size() < 4 ? ".x" : ".y"), spec.x + ", " + spec.y,
                       std::string("cannot be compiled: ") + e.what());
  }
}

// muparser's value of x or y at t, for the cross-check
double muparser_value(const ExpressionSpec& spec, const std::string& text, double t) {
  MuReader mu(spec, text);
  return mu.at(t);
}

}  // namespace detail
}  // namespace nhtrack
