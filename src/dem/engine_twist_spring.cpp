// Engine::step_impl for Twist::spring, the separate twisting spring, compiled apart from the other
// laws' steps (engine.cpp) so that it does not take their inlining budget (engine_step.hpp).
#include "dem/engine_step.hpp"

namespace gh::dem {

template void Engine::step_impl<true, LawOptions<Twist::spring>>(bool);
template void Engine::step_impl<false, LawOptions<Twist::spring>>(bool);

}  // namespace gh::dem
