// Everything one workcell file holds (schema: examples/workcells/idf_upv_kr15_2.toml), read and parsed
// once: the cell, its [tracker] options and its collision model ([[collision]], [table]). The post uses
// this; workcell_io.hpp reads the cell alone.
#pragma once

#include <memory>
#include <string>

#include "millcell/collision.hpp"
#include "millcell/tracker.hpp"
#include "millcell/workcell.hpp"

namespace millcell {

struct WorkcellFile {
  std::shared_ptr<const Workcell> cell;
  TrackerOptions tracker;    ///< [tracker], validated against the cell (defaults where absent)
  CollisionModel collision;  ///< [[collision]] and [table] (the built-in capsules without [[collision]])
};

/// Reads `path` once. Throws InputError naming the file, the line and the key, as load_workcell,
/// parse_tracker_options and parse_collision_model do (in that order).
WorkcellFile load_workcell_file(const std::string& path);

}  // namespace millcell
