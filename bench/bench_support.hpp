#pragma once
// Images of the standard suite for the benchmarks, rendered in memory with their ground truth.

#include <string>
#include <utility>
#include <vector>

#include "fieldline/image.hpp"
#include "fieldline/truth/renderer.hpp"

namespace fieldline::bench {

struct BenchImage {
  Look look = Look::clean;
  int width = 0, height = 0;
  Image colour;
  Image grey;
  GroundTruth truth;
};

/// Renders `scenes_per_look` scenes of every look of the suite at each size (the suite's sizes if
/// `sizes` is empty), the same poses at every size, on all cores. Throws on a bad suite file.
std::vector<BenchImage> suite_images(const std::string& suite_path, int scenes_per_look,
                                     std::vector<std::pair<int, int>> sizes = {});

/// Percentile (0..100) of `values` by nearest rank; NaN when empty.
double percentile(std::vector<double> values, double p);

/// A short description of this machine (CPU model, cores, compiler) for reports.
std::string machine_description();

}  // namespace fieldline::bench
