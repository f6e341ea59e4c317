/* symdock flight — host-side names of the float build.
 *
 * A flight build never defines SDF_HOST_FLOAT_NAMES. The host build of the float library
 * (symdock_flight_float, docs/flight.md §5.1) does, and so does any host program that includes
 * symdock_flight.h for it: every public identifier then carries the prefix sdff_ instead of sdf_,
 * so that one host program (the float SIL test) links the double and the float library side by side
 * without a clash of symbols or of C++ type definitions. The source code keeps the ICD names. */
#ifndef SDF_HOST_FLOAT_NAMES_H
#define SDF_HOST_FLOAT_NAMES_H

#define sdf_init sdff_init
#define sdf_step sdff_step
#define sdf_rate sdff_rate
#define sdf_crc32 sdff_crc32
#define sdf_plan_header_crc sdff_plan_header_crc
#define sdf_plan_crc sdff_plan_crc
#define sdf_symmetric_joints sdff_symmetric_joints
#define sdf_forward_kinematics sdff_forward_kinematics
#define sdf_sigma_min sdff_sigma_min
#define sdf_solve_rate sdff_solve_rate
#define sdf_trajectory_evaluate sdff_trajectory_evaluate

#define sdf_model sdff_model
#define sdf_gains sdff_gains
#define sdf_limits sdff_limits
#define sdf_timing sdff_timing
#define sdf_trajectory sdff_trajectory
#define sdf_target sdff_target
#define sdf_plan sdff_plan
#define sdf_input sdff_input
#define sdf_output sdff_output
#define sdf_tracker sdff_tracker
#define sdf_status sdff_status
#define sdf_mode sdff_mode

#endif /* SDF_HOST_FLOAT_NAMES_H */
