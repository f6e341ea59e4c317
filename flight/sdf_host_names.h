/* symdock flight — host-side names of the float and the wide builds.
 *
 * A flight build defines neither SDF_HOST_FLOAT_NAMES nor SDF_HOST_WIDE_NAMES. The host builds of
 * the float library (symdock_flight_float) and of the wide library (symdock_flight_wide),
 * docs/flight.md §5.1, define one, and so does any host program that includes
 * symdock_flight.h for them: every public identifier then carries the prefix sdff_ (float) or sdfw_
 * (wide) instead of sdf_, so that one host program links the double library and the other build side
 * by side without a clash of symbols or of C++ type definitions. The source code keeps the ICD names. */
#ifndef SDF_HOST_NAMES_H
#define SDF_HOST_NAMES_H

#if defined(SDF_HOST_FLOAT_NAMES) && defined(SDF_HOST_WIDE_NAMES)
#error "define at most one of SDF_HOST_FLOAT_NAMES and SDF_HOST_WIDE_NAMES"
#endif
#ifdef SDF_HOST_FLOAT_NAMES
#define SDF_HOST_NAME(name) sdff_##name
#else
#define SDF_HOST_NAME(name) sdfw_##name
#endif

#define sdf_init_abi SDF_HOST_NAME(init_abi)
#define sdf_step SDF_HOST_NAME(step)
#define sdf_rate SDF_HOST_NAME(rate)
#define sdf_crc32 SDF_HOST_NAME(crc32)
#define sdf_plan_header_crc SDF_HOST_NAME(plan_header_crc)
#define sdf_plan_crc SDF_HOST_NAME(plan_crc)
#define sdf_symmetric_joints SDF_HOST_NAME(symmetric_joints)
#define sdf_forward_kinematics SDF_HOST_NAME(forward_kinematics)
#define sdf_sigma_min SDF_HOST_NAME(sigma_min)
#define sdf_solve_rate SDF_HOST_NAME(solve_rate)
#define sdf_trajectory_evaluate SDF_HOST_NAME(trajectory_evaluate)

#define sdf_model SDF_HOST_NAME(model)
#define sdf_gains SDF_HOST_NAME(gains)
#define sdf_limits SDF_HOST_NAME(limits)
#define sdf_timing SDF_HOST_NAME(timing)
#define sdf_trajectory SDF_HOST_NAME(trajectory)
#define sdf_target SDF_HOST_NAME(target)
#define sdf_plan SDF_HOST_NAME(plan)
#define sdf_input SDF_HOST_NAME(input)
#define sdf_output SDF_HOST_NAME(output)
#define sdf_hold SDF_HOST_NAME(hold)
#define sdf_tracker SDF_HOST_NAME(tracker)
#define sdf_status SDF_HOST_NAME(status)
#define sdf_mode SDF_HOST_NAME(mode)

#endif /* SDF_HOST_NAMES_H */
