#pragma once
/// Data files compiled into the executable (so it runs from anywhere).
namespace hertzcont::app {

/// Contents of data/materials.json.
const char* MaterialsJson();

}  // namespace hertzcont::app
