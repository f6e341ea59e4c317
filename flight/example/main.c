/* symdock flight example — a fixed-rate firmware around the onboard tracker (docs/flight.md §5.4).
 *
 *   init:    sdf_init on the compiled-in plan (sdf_plan_data.c); a refused plan is never flown.
 *   loop:    at each control sample (the time the tracker asked for, out.t_next) read the sensors,
 *            sdf_step, apply out.rate; between samples a servo loop applies sdf_rate. Every sample
 *            checks its overrun: sdf_step and the command must finish within one control period.
 *   faults:  in the safe hold the tracker commands zero rate. While the plan has time left the
 *            firmware resumes at the next sample (sdf_init_at at that sample's time, at most
 *            EXAMPLE_MAX_RESUMES times); otherwise the run ends.
 *   end:     captured, or a fault that cannot be resumed: the plant reports it and main returns
 *            0 (captured) or 1.
 * The plant (plant.h) is the board's sensors and actuators: the symmetric model on the board, or
 * the host's simulation over the processor-in-the-loop link. */
#include "board.h"
#include "plant.h"
#include "sdf_plan_data.h"
#include "symdock_flight.h"

#ifndef EXAMPLE_MAX_RESUMES
#define EXAMPLE_MAX_RESUMES 3
#endif

static sdf_tracker tracker;

static void report_fault(sdf_time t, sdf_status st, int32_t resume) {
  board_puts("example: safe hold at t = ");
  board_put_fixed(t, 3);
  board_puts(" s, status ");
  board_put_int(st);
  board_puts(resume ? ": resuming at the next sample\n" : ": not resumed\n");
}

int main(void) {
  const sdf_plan *plan = &symdock_plan;
  const sdf_time t_end = plan->trajectory.knot_t[plan->trajectory.n_knots - 1] + plan->timing.extra_time;
  const uint64_t period = (uint64_t)(plan->timing.sampling_time * (double)board_tick_rate());
  sdf_input in = {0};
  sdf_output out = {0};
  sdf_real rate[SDF_MAX_FULL_JOINTS];
  sdf_time t_due = 0.0, t_servo = 0.0;
  sdf_status st;
  uint64_t c0, c1;
  uint32_t overruns = 0u;
  int32_t resumes = 0, resume_pending = 0;

  board_init();
  c0 = board_ticks();
  st = sdf_init(&tracker, plan);
  c1 = board_ticks();
  if (plant_init(plan, st, board_instructions(c0, c1)) != 0 || st != SDF_OK) {
    board_puts("example: the plan is refused: not flown\n");
    return 1;
  }
  for (;;) {
    if (plant_sample(t_due, &in) != PLANT_SAMPLE) break;
    c0 = board_ticks();
    if (resume_pending) { /* the documented resume: re-initialise at this sample's time */
      resume_pending = 0;
      st = sdf_init_at(&tracker, plan, in.t);
      if (st != SDF_OK) {
        report_fault(in.t, st, 0);
        plant_finish(SDF_MODE_SAFE_HOLD);
        return 1;
      }
    }
    st = sdf_step(&tracker, &in, &out);
    c1 = board_ticks();
    plant_command(&out, board_instructions(c0, c1));
    if (board_ticks() - c0 > period) ++overruns;
    if (out.mode == SDF_MODE_CAPTURED) {
      plant_finish(out.mode);
      break;
    }
    if (out.mode == SDF_MODE_SAFE_HOLD) {
      const int32_t resume = resumes < EXAMPLE_MAX_RESUMES && in.t + plan->timing.sampling_time < t_end &&
                             st != SDF_ERR_TIMEOUT && st != SDF_ERR_SINGULAR;
      report_fault(in.t, st, resume);
      if (!resume) {
        plant_finish(out.mode);
        return 1;
      }
      ++resumes;
      resume_pending = 1;
      out.t_next = in.t + plan->timing.sampling_time;
    }
    t_due = out.t_next;
    while (plant_servo(t_due, &t_servo) == PLANT_SERVO) {
      c0 = board_ticks();
      st = sdf_rate(&tracker, t_servo, rate);
      c1 = board_ticks();
      plant_servo_command(t_servo, rate, st, board_instructions(c0, c1));
    }
  }
  board_puts("example: overruns ");
  board_put_int(overruns);
  board_puts(", resumes ");
  board_put_int(resumes);
  board_puts("\n");
  return out.mode == SDF_MODE_CAPTURED ? 0 : 1;
}
