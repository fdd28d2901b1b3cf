#pragma once
// The specimen file (`grainhodge specimen CONFIG.toml`; docs/specimen.md lists every key with its
// unit, default and range): read into SpecimenParams, every problem collected before any work.
#include <filesystem>
#include <string>

#include "core/config.hpp"
#include "core/json.hpp"
#include "specimen/generator.hpp"

namespace gh::specimen {

// Reads the root keys, [box], [grading], [material] (dem/material_config.hpp: the scenario's keys)
// and [compaction]; unknown keys and range problems are reported by cfg.finish() (InputError).
SpecimenParams read_specimen_config(Config& cfg);

// Every parameter as read (SI units, angles in degrees; the grading as its curve), for specimen.json.
Json parameters_json(const SpecimenParams& p);

// The files of `grainhodge specimen` in `dir`: specimen.csv (the packing, with its box and a comment
// naming e0, σc and the seed), specimen.xdmf + specimen.h5 (ParaView) and specimen.json (the result
// and every parameter as read; `config` names the file they came from).
void write_specimen_outputs(const std::filesystem::path& dir, const SpecimenParams& p, const SpecimenResult& r,
                            const std::string& config);

// Every key of a specimen file as the reader reads it, for the generated reference.
std::vector<KeyDescription> specimen_keys();

}  // namespace gh::specimen
