// The config's keys that take one of a few words, as enums: a header of their own so that a
// solver module can name its choice (lbm's Collision) without the whole config.
// core/config.hpp parses them (its Names lists each enum's words in the order of its values).
#pragma once

namespace runout {

enum class Precision { f64, f32 };                 // "double", "float"
enum class Collision { trt, mrt, bgk };             // "trt", "mrt", "bgk"
enum class Coupling { ibb, psm };                   // "ibb", "psm"
enum class CheckpointClock { wall, sim };           // "wall", "sim"
enum class FroudeDensity { bulk, grain };           // "bulk", "grain"
enum class Scenario { collapse, cavity, poiseuille, taylor_green, cylinder };
enum class Backend { cpu, opencl };                 // "cpu", "opencl"
enum class GrainsBackend { fluid, cpu, opencl };   // "fluid" (where the fluid is), "cpu", "opencl"
enum class View { world, bed };                     // "world", "bed"

}  // namespace runout
