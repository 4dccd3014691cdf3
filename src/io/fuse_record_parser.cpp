#include "io/fuse_record_parser.hpp"

#include <bit>
#include <cmath>
#include <string>

#include <simdjson.h>

namespace contactfuse {
namespace {

namespace dom = simdjson::dom;

/// A number as the reference parser would read it. −0 is left to the reference: JSON "-0" is an
/// integer there (+0.0) but −0.0 here.
bool number(dom::element e, double& out) {
  if (e.get_double().get(out) != simdjson::SUCCESS) return false;
  return !(out == 0.0 && std::signbit(out));
}

bool text(dom::element e, std::string& out) {
  std::string_view s;
  if (e.get_string().get(s) != simdjson::SUCCESS || s.empty()) return false;
  out.assign(s);
  return true;
}

bool triples(dom::element e, std::vector<double>& a, std::vector<double>& b, std::vector<double>& c) {
  dom::array list;
  if (e.get_array().get(list) != simdjson::SUCCESS) return false;
  const std::size_t n = list.size();
  a.reserve(n), b.reserve(n), c.reserve(n);
  for (dom::element t : list) {
    dom::array xyz;
    if (t.get_array().get(xyz) != simdjson::SUCCESS || xyz.size() != 3) return false;
    double v[3];
    int i = 0;
    for (dom::element coordinate : xyz)
      if (!number(coordinate, v[i++])) return false;
    a.push_back(v[0]), b.push_back(v[1]), c.push_back(v[2]);
  }
  return true;
}

enum Field : unsigned {
  kT = 1u << 0,
  kSource = 1u << 1,
  kType = 1u << 2,
  kPoints = 1u << 3,
  kLikelihood = 1u << 4,
  kForce = 1u << 5,
  kSources = 1u << 6,
  kDetach = 1u << 7,
  kReplace = 1u << 8,
};

unsigned field_of(std::string_view key) {
  if (key == "t") return kT;
  if (key == "source") return kSource;
  if (key == "type") return kType;
  if (key == "points") return kPoints;
  if (key == "likelihood") return kLikelihood;
  if (key == "force") return kForce;
  if (key == "sources") return kSources;
  if (key == "detach") return kDetach;
  if (key == "replace") return kReplace;
  return 0;
}

}  // namespace

struct FuseRecordParser::Impl {
  dom::parser parser;
};

FuseRecordParser::FuseRecordParser() : impl_(std::make_unique<Impl>()) {}
FuseRecordParser::~FuseRecordParser() = default;

void FuseRecordParser::parse(std::string_view line, FuseRecord& out) {
  if (!parse_fast(line, out)) parse_fuse_record(line, out);
}

bool FuseRecordParser::parse_fast(std::string_view line, FuseRecord& out) {
  // simdjson's buffers grow to the largest document and stay: an occasional huge record gets a parser
  // of its own, so a long stream does not keep ~14 bytes per byte of it.
  constexpr std::size_t kSharedParserMax = std::size_t{4} << 20;
  std::unique_ptr<dom::parser> own;
  dom::parser* parser = &impl_->parser;
  if (line.size() > kSharedParserMax) parser = (own = std::make_unique<dom::parser>()).get();
  dom::element doc;
  if (parser->parse(line.data(), line.size()).get(doc) != simdjson::SUCCESS) return false;
  dom::object record;
  if (doc.get_object().get(record) != simdjson::SUCCESS) return false;
  unsigned seen = 0;
  dom::element value[9];
  for (dom::key_value_pair field : record) {
    const unsigned f = field_of(field.key);
    if (f == 0 || (seen & f)) return false;  // unknown or repeated field
    seen |= f;
    value[std::countr_zero(f)] = field.value;
  }
  const auto at = [&](Field f) { return value[std::countr_zero(static_cast<unsigned>(f))]; };

  if (seen & kSources) {  // header
    if (seen != kSources) return false;
    dom::array list;
    if (at(kSources).get_array().get(list) != simdjson::SUCCESS) return false;
    out.kind = FuseRecord::Kind::kHeader;
    out.sources.clear();
    for (dom::element e : list) {
      std::string name;
      if (!text(e, name)) return false;
      for (const auto& s : out.sources)
        if (s == name) return false;
      out.sources.push_back(std::move(name));
    }
    return true;
  }

  out.cloud = HypothesisCloud{};
  HypothesisCloud& c = out.cloud;
  if (!(seen & kT) || !(seen & kSource) || !number(at(kT), c.t_s) || !text(at(kSource), c.source)) return false;
  if (seen & kDetach) {
    bool flag = false;
    if (seen != (kT | kSource | kDetach) || at(kDetach).get_bool().get(flag) != simdjson::SUCCESS || !flag)
      return false;
    out.kind = FuseRecord::Kind::kDetach;
    return true;
  }

  out.kind = FuseRecord::Kind::kCloud;
  if (!(seen & kPoints) || !(seen & kLikelihood)) return false;
  if (seen & kType) {
    std::string type;
    if (!text(at(kType), type) || !parse_hypothesis_type(type, c.type)) return false;
  }
  if (!triples(at(kPoints), c.x_m, c.y_m, c.z_m)) return false;
  const std::size_t n = c.size();
  dom::array list;
  double all = 0.0;
  if (at(kLikelihood).get_array().get(list) == simdjson::SUCCESS) {
    if (list.size() != n) return false;
    c.likelihood.reserve(n);
    for (dom::element e : list) {
      double p = 0.0;
      if (!number(e, p)) return false;
      c.likelihood.push_back(p);
    }
    if (c.likelihood.size() != n) return false;  // simdjson's size() saturates at 2^24 − 1
  } else if (number(at(kLikelihood), all) && all >= 0.0 && all <= 1.0) {
    c.likelihood.assign(n, all);
  } else {
    return false;
  }
  if (seen & kReplace) {
    if (at(kReplace).get_bool().get(c.replace) != simdjson::SUCCESS) return false;
  }
  if (seen & kForce) {
    if (!triples(at(kForce), c.fx_n, c.fy_n, c.fz_n) || c.fx_n.size() != n) return false;  // counted, not size()
  }
  return true;
}

}  // namespace contactfuse
