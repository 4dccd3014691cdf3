#include "contactfuse/sim/experiment_report.hpp"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <fstream>
#include <optional>
#include <sstream>

#include "util/atomic_file.hpp"

namespace contactfuse {
namespace {

std::string fixed(double v, int decimals) {
  char b[64];
  std::snprintf(b, sizeof b, "%.*f", decimals, v);
  return b;
}

/// Whole or not at all (util/atomic_file.hpp): a killed experiment leaves no table that looks complete.
void write_file(const std::string& path, const std::string& text, const char* what) {
  write_file_atomically<OutputError>(path, text, what);
}

/// CSV field: quoted when it holds a comma, a quote or a line break.
std::string csv(const std::string& s) {
  if (s.find_first_of(",\"\n\r") == std::string::npos) return s;
  std::string q = "\"";
  for (const char c : s) q += c == '"' ? std::string("\"\"") : std::string(1, c);
  return q + "\"";
}

/// Text for SVG: names come from users (mesh file names).
std::string xml(const std::string& s) {
  std::string out;
  for (const char c : s)
    out += c == '&' ? "&amp;" : c == '<' ? "&lt;" : c == '>' ? "&gt;" : c == '"' ? "&quot;" : std::string(1, c);
  return out;
}

const SeedRow* seed_row(const std::string& configuration) {
  for (const SeedRow& r : kSeedTable)
    if (configuration == r.configuration) return &r;
  return nullptr;
}

}  // namespace

static std::string optional_fixed(const std::optional<double>& v, int decimals) {
  return v ? fixed(*v, decimals) : std::string();
}

void write_table_csv(const std::vector<TableRow>& rows, const std::string& path) {
  std::string text =
      "configuration,detected,total,detection_rate,epsilon_cm,sigma_cm,false_contacts,touches_detected,touches_total,"
      "persistence,latency_s,detected_10cm_any_frame,epsilon_10cm_any_frame_cm\n";
  for (const TableRow& r : rows) {
    text += csv(r.configuration) + ',' + std::to_string(r.detected) + ',' + std::to_string(r.total) + ',' +
            (r.total ? fixed(r.detection_rate, 4) : std::string()) + ',' +
            (r.detected ? fixed(r.epsilon_cm, 3) : std::string()) + ',' +
            (r.detected ? fixed(r.sigma_cm, 3) : std::string()) + ',' + std::to_string(r.false_contacts) + ',' +
            std::to_string(r.touches_detected) + ',' + std::to_string(r.touches_total) + ',' + fixed(r.persistence, 4) +
            ',' + optional_fixed(r.latency_s, 3) + ',' + std::to_string(r.detected_any_frame) + ',' +
            (r.detected_any_frame ? fixed(r.epsilon_any_frame_cm, 3) : std::string()) + '\n';
  }
  write_file(path, text, "table");
}

void write_table_md(const std::vector<TableRow>& rows, const std::vector<std::string>& notes, const std::string& path) {
  std::string text =
      "Strict measures at the last frame of the hold: one-to-one within 2 cm (docs/experiment.md, *Measures*).\n\n"
      "| configuration | contacts matched | touches detected | ε cm | σ cm | false contacts | persistence | latency s |"
      " loose: any frame ≤ 10 cm | detected (seed) | ε cm (seed) |\n"
      "|---|---|---|---|---|---|---|---|---|---|---|\n";
  for (const TableRow& r : rows) {
    const auto share = [](std::size_t a, std::size_t b) {
      return std::to_string(a) + "/" + std::to_string(b) +
             (b ? " (" + fixed(100.0 * static_cast<double>(a) / static_cast<double>(b), 1) + " %)" : "");
    };
    text += "| " + r.configuration + " | " + share(r.detected, r.total) + " | " +
            share(r.touches_detected, r.touches_total) + " | " + (r.detected ? fixed(r.epsilon_cm, 2) : "–") + " | " +
            (r.detected ? "±" + fixed(r.sigma_cm, 2) : "–") + " | " + std::to_string(r.false_contacts) + " | " +
            fixed(100.0 * r.persistence, 1) + " % | " +
            (r.latency_s ? fixed(*r.latency_s, 2) + " (" + std::to_string(r.latency_touches) + ")" : "–") + " | " +
            std::to_string(r.detected_any_frame) + "/" + std::to_string(r.total) +
            (r.detected_any_frame ? ", " + fixed(r.epsilon_any_frame_cm, 2) + " cm" : "") + " | ";
    if (const SeedRow* s = seed_row(r.configuration)) {
      text += std::to_string(s->detected) + "/" + std::to_string(s->total) + " (" +
              fixed(100.0 * s->detected / s->total, 1) + " %) | " + fixed(s->epsilon_cm, 2) + " |\n";
    } else {
      text += "– | – |\n";
    }
  }
  for (const std::string& n : notes) text += "\n" + n + "\n";
  write_file(path, text, "table");
}

void write_touches_csv(const std::vector<TouchScore>& scores, const std::string& path) {
  std::string text =
      "configuration,object,touch,style,contact,in_last_frame,matched,epsilon_cm,sigma_cm,frames_in_contact,frames_"
      "matched,"
      "touch_false_contacts,touch_latency_s,detected_10cm_any_frame,epsilon_10cm_any_frame_cm\n";
  for (const TouchScore& t : scores)
    for (const ContactScore& c : t.contacts)
      text += csv(t.configuration) + ',' + csv(t.object) + ',' + std::to_string(t.touch) + ',' + csv(t.style) + ',' +
              std::to_string(c.id) + ',' + (c.in_last_frame ? "1" : "0") + ',' + (c.matched ? "1" : "0") + ',' +
              (c.matched ? fixed(100.0 * c.epsilon_m, 3) : std::string()) + ',' +
              (c.matched ? fixed(100.0 * c.sigma_m, 3) : std::string()) + ',' + std::to_string(c.frames_in_contact) +
              ',' + std::to_string(c.frames_matched) + ',' + std::to_string(t.false_contacts) + ',' +
              optional_fixed(t.latency_s, 3) + ',' + (c.detected_any_frame ? "1" : "0") + ',' +
              (c.detected_any_frame ? fixed(100.0 * c.epsilon_any_frame_m, 3) : std::string()) + '\n';
  write_file(path, text, "touches table");
}

void write_figure_svg(const std::vector<TouchScore>& scores, const std::vector<std::string>& configurations,
                      const std::string& path) {
  // Fig. 4.15: one panel per configuration, one slot per true contact (the same slots in every panel),
  // a bar of height ε and a whisker of ±σ where it was detected, a grey cross where it was not.
  constexpr double kSlot = 10, kPanel = 90, kLeft = 60, kTop = 20, kMaxCm = 8, kGap = 24;
  std::vector<std::vector<const ContactScore*>> slots(configurations.size());
  std::vector<std::string> slot_object;
  for (std::size_t k = 0; k < configurations.size(); ++k)
    for (const TouchScore& t : scores) {
      if (t.configuration != configurations[k]) continue;
      for (const ContactScore& c : t.contacts) {
        if (!c.in_last_frame) continue;
        slots[k].push_back(&c);
        if (k == 0) slot_object.push_back(t.object);
      }
    }
  std::size_t n = 0;
  for (const auto& s : slots) n = std::max(n, s.size());
  const double width = kLeft + kSlot * static_cast<double>(std::max<std::size_t>(n, 1)) + 20;
  const double height = kTop + (kPanel + kGap) * static_cast<double>(configurations.size()) + 20;
  const auto y_of = [&](std::size_t panel, double cm) {
    return kTop + (kPanel + kGap) * static_cast<double>(panel) + kPanel * (1.0 - std::min(cm, kMaxCm) / kMaxCm);
  };
  std::ostringstream svg;
  svg << "<svg xmlns=\"http://www.w3.org/2000/svg\" width=\"" << fixed(width, 0) << "\" height=\"" << fixed(height, 0)
      << "\" font-family=\"sans-serif\" font-size=\"10\">\n<rect width=\"100%\" height=\"100%\" fill=\"white\"/>\n";
  for (std::size_t k = 0; k < configurations.size(); ++k) {
    std::size_t detected = 0;
    for (const ContactScore* c : slots[k]) detected += c->matched;
    svg << "<text x=\"" << fixed(kLeft, 0) << "\" y=\"" << fixed(y_of(k, kMaxCm) - 6, 1) << "\" font-weight=\"bold\">"
        << xml(configurations[k]) << " — " << detected << "/" << slots[k].size() << " matched at the hold</text>\n";
    for (double cm = 0; cm <= kMaxCm; cm += 2)  // grid and axis labels every 2 cm
      svg << "<line x1=\"" << fixed(kLeft, 0) << "\" x2=\"" << fixed(width - 20, 0) << "\" y1=\""
          << fixed(y_of(k, cm), 1) << "\" y2=\"" << fixed(y_of(k, cm), 1) << "\" stroke=\"#ddd\"/><text x=\""
          << fixed(kLeft - 6, 0) << "\" y=\"" << fixed(y_of(k, cm) + 3, 1) << "\" text-anchor=\"end\">" << fixed(cm, 0)
          << " cm</text>\n";
    for (std::size_t i = 0; i < slots[k].size(); ++i) {
      const ContactScore& c = *slots[k][i];
      const double x = kLeft + kSlot * static_cast<double>(i);
      if (!c.matched) {
        const double y = y_of(k, 0);
        svg << "<path d=\"M" << fixed(x + 2, 1) << ' ' << fixed(y - 3, 1) << "l6 6M" << fixed(x + 8, 1) << ' '
            << fixed(y - 3, 1) << "l-6 6\" stroke=\"#999\"/>\n";
        continue;
      }
      const double e = 100.0 * c.epsilon_m, s = 100.0 * c.sigma_m;
      svg << "<rect x=\"" << fixed(x + 1, 1) << "\" y=\"" << fixed(y_of(k, e), 2) << "\" width=\""
          << fixed(kSlot - 2, 0) << "\" height=\"" << fixed(y_of(k, 0) - y_of(k, e), 2)
          << "\" fill=\"#4a8\"/>\n<line x1=\"" << fixed(x + kSlot / 2, 1) << "\" x2=\"" << fixed(x + kSlot / 2, 1)
          << "\" y1=\"" << fixed(y_of(k, std::max(0.0, e - s)), 2) << "\" y2=\"" << fixed(y_of(k, e + s), 2)
          << "\" stroke=\"black\"/>\n";
    }
  }
  // Object names under the last panel, at the first slot of each object.
  for (std::size_t i = 0; i < slot_object.size(); ++i)
    if (i == 0 || slot_object[i] != slot_object[i - 1])
      svg << "<text x=\"" << fixed(kLeft + kSlot * static_cast<double>(i), 1) << "\" y=\"" << fixed(height - 6, 0)
          << "\">" << xml(slot_object[i]) << "</text>\n";
  svg << "</svg>\n";
  write_file(path, svg.str(), "figure");
}

}  // namespace contactfuse
