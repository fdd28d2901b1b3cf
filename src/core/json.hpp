#pragma once
// JSON summaries (nlohmann::json), written atomically.
#include <filesystem>
#include <nlohmann/json.hpp>

namespace gh {
using Json = nlohmann::ordered_json;
void write_json(const std::filesystem::path& path, const Json& j);
Json read_json(const std::filesystem::path& path);
}  // namespace gh
