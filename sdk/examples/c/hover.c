/* A vehicle agent in C: it flies to the place its formation reference names and holds it
 * there, heading as the reference says, by sending position setpoints to the vehicle's
 * onboard loop (docs/setpoints.md). Built and flown by the suite's `c_abi` test; by hand:
 *
 *   cargo build --release -p swarm-agent-sdk
 *   cc -O2 -Isdk/include sdk/examples/c/hover.c -Ltarget/release -lswarm_agent_sdk \
 *      -Wl,-rpath,"$PWD/target/release" -o target/release/hover
 *   swarm run scenarios/c1-goal.toml --agent-cmd target/release/hover
 *
 * The setpoints carry no avoidance: on c1-goal's twelve vehicles two pass inside the safety
 * radius on the way (docs/external-agents.md).
 */
#include <stdio.h>

#include "swarm_agent.h"

static int32_t step(void *user, const swarm_Vehicle *vehicle,
                    const swarm_Perception *perception, swarm_Command *command) {
    unsigned long *steps = user;
    if (vehicle->model != 1) {
        fprintf(stderr, "hover: vehicle %u is not a quadrotor\n", vehicle->id);
        return 1;
    }
    command->kind = SWARM_COMMAND_KIND_POSITION;
    for (int k = 0; k < 3; k++) {
        command->vector[k] = perception->reference.position[k];
    }
    command->yaw = perception->reference.heading;
    *steps += 1;
    return 0;
}

int main(void) {
    unsigned long steps = 0;
    int32_t code = swarm_fly(step, &steps);
    fprintf(stderr, "hover: %lu steps, exit %d\n", steps, code);
    return code;
}
