#pragma once
// Checkpoint state of the drying models: every pellet's state (sorted by id) and the
// running totals, bit for bit (drying_checkpoint.cpp, part of the drying-node program).

#include <string>

#include "wurster/drying/film_drying.hpp"
#include "wurster/drying/lumped_heat.hpp"

namespace wurster::drying {

/// Writes the model's state to `file` atomically.
void save_film_state(const FilmDrying& model, const std::string& file);
void save_lumped_state(const LumpedHeat& model, const std::string& file);
/// Replaces the model's state by the saved one (node::CheckpointError if damaged).
void load_film_state(FilmDrying& model, const std::string& file);
void load_lumped_state(LumpedHeat& model, const std::string& file);

}  // namespace wurster::drying
