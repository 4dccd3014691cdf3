// contactfuse — the experiment's outputs: Table 4.1 as measured beside the seed's, per-touch results,
// and a picture in the style of the seed's Fig. 4.15.
//
//   write_table_csv(rows, "out/table.csv")     configuration,detected,total,detection_rate,epsilon_cm,sigma_cm,
//                                              false_contacts (the strict measures, experiment_metrics.hpp), then
//                                              touches_detected,touches_total,persistence,latency_s,
//                                              detected_10cm_any_frame,epsilon_10cm_any_frame_cm
//   write_table_md(rows, notes, "out/table.md")  measured beside the seed's Table 4.1
//   write_touches_csv(scores, "out/touches.csv") one row per configuration × true contact
//   write_figure_svg(scores, configurations, "out/figure.svg")  a panel per configuration, a slot per
//                                              true contact of a last frame, a bar for ε and a whisker for ±σ
//                                              where it was matched at the hold
//
// Errors: OutputError naming the file. Thread-safety: pure functions.
#pragma once

#include <string>
#include <vector>

#include "contactfuse/sim/experiment_metrics.hpp"

namespace contactfuse {

/// The seed's Table 4.1 (43 touches on a real robot), for comparison.
struct SeedRow {
  const char* configuration;
  int detected, total;
  double epsilon_cm, sigma_cm;
};
inline constexpr SeedRow kSeedTable[] = {{"Tactile", 9, 43, 1.25, 0.20},
                                         {"Force", 34, 43, 5.37, 1.18},
                                         {"Range", 25, 43, 3.74, 0.73},
                                         {"All", 39, 43, 4.31, 1.10},
                                         {"All+Simulator", 39, 43, 3.33, 1.11}};

/// Numbers: rates with 4 decimals, ε and σ in cm with 3, latency in s with 3; empty when undefined.
void write_table_csv(const std::vector<TableRow>& rows, const std::string& path);
/// A Markdown table of the measured rows beside the seed's, then `notes` (parameters of the run,
/// why figures differ) as paragraphs.
void write_table_md(const std::vector<TableRow>& rows, const std::vector<std::string>& notes, const std::string& path);
void write_touches_csv(const std::vector<TouchScore>& scores, const std::string& path);
void write_figure_svg(const std::vector<TouchScore>& scores, const std::vector<std::string>& configurations,
                      const std::string& path);

}  // namespace contactfuse
