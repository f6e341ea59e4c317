/* symdock flight example — where the firmware's measurements come from and its commands go
 * (docs/flight.md §5.4). Two implementations:
 *   plant_model.c  the symmetric model integrated on the board (`make qemu-m7`, `make qemu-m4f`):
 *                  a stand-in for the real encoders, camera and joint servos;
 *   plant_link.c   the processor-in-the-loop link (`symdock verify DIR --pil ...`): the sensors and
 *                  actuators are the host's simulation of the true free-floating chain, over UART1.
 * Times are seconds since the plan's start (sdf_time). */
#ifndef SDF_EXAMPLE_PLANT_H
#define SDF_EXAMPLE_PLANT_H

#include "symdock_flight.h"

#define PLANT_SAMPLE 0 /* plant_sample: a sample was read */
#define PLANT_END 1    /* plant_sample: the run is over */
#define PLANT_SERVO 0  /* plant_servo: a servo tick inside the hold */
#define PLANT_DUE 1    /* plant_servo: the next control sample is due */

/* Starts the plant after sdf_init returned `init_status` in `init_insns` instructions; returns 0,
 * or non-zero when the plant cannot run this plan. */
int32_t plant_init(const sdf_plan *plan, sdf_status init_status, uint32_t init_insns);
/* Waits for the control sample due at t_due and reads the sensors into *in. */
int32_t plant_sample(sdf_time t_due, sdf_input *in);
/* Applies the sample's command (out->rate) until the next servo tick; step_insns: sdf_step's cost. */
void plant_command(const sdf_output *out, uint32_t step_insns);
/* Waits for the next servo tick before the sample due at t_due: PLANT_SERVO with *t, or PLANT_DUE. */
int32_t plant_servo(sdf_time t_due, sdf_time *t);
/* Applies the servo tick's command (sdf_rate's, status st). */
void plant_servo_command(sdf_time t, const sdf_real rate[], sdf_status st, uint32_t rate_insns);
/* The run ended in `mode` at the last sample: reports it (and waits for the host's end of run). */
void plant_finish(sdf_mode mode);

#endif /* SDF_EXAMPLE_PLANT_H */
