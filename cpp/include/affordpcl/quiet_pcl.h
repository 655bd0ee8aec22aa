// Silences PCL's console while a call runs.
//
// PCL reports on stderr what we either raise as an exception (parse errors) or
// expect as part of the algorithm (RANSAC drawing a collinear sample on a small
// or degenerate cloud); a library must not print either to its users' terminals.
#pragma once

#include <pcl/console/print.h>

namespace affordpcl {

struct QuietPcl {
  pcl::console::VERBOSITY_LEVEL previous = pcl::console::getVerbosityLevel();
  QuietPcl() { pcl::console::setVerbosityLevel(pcl::console::L_ALWAYS); }
  ~QuietPcl() { pcl::console::setVerbosityLevel(previous); }
  QuietPcl(const QuietPcl&) = delete;
  QuietPcl& operator=(const QuietPcl&) = delete;
};

}  // namespace affordpcl
