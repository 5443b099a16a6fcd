// Entry point of the patrol observer program on every target; the logic is in patrol_onboard.cpp.
#include "patrol_onboard.hpp"

int main() { return irl::firmware::RunPatrolOnboard(); }
