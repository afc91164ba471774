// ppos_analyze: Table 1, curves and figures of the paper from training bags.

#include <iostream>

#include "ppos/analysis/analysis_options.hpp"
#include "ppos/analysis/analysis_pipeline.hpp"

int main(int argc, char** argv) {
  using namespace ppos::analysis;
  try {
    return run_analysis(parse_command_line(argc, argv), std::cout, std::cerr);
  } catch (const HelpRequested&) {
    std::cout << usage_text();
    return 0;
  } catch (const UsageError& e) {
    std::cerr << "ppos_analyze: " << e.what() << "\n\n" << usage_text();
    return 2;
  }
}
