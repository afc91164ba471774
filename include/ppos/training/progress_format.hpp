#pragma once
/// @file
/// The format of a progress file (training::ProgressFile writes it, ppos_analyze reads it): its
/// first line. Dependency-free, so that a reader needs nothing of the trainer.

namespace ppos::training {

/// First line of every progress file (its format and version).
inline constexpr const char* kProgressFormatLine = "# ppos progress 1";

}  // namespace ppos::training
