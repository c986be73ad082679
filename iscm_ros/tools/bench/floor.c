// Copyright 2026 iscm_ros developers
//
// Licensed under the Apache License, Version 2.0 (the "License");
// you may not use this file except in compliance with the License.
// You may obtain a copy of the License at
//
//     http://www.apache.org/licenses/LICENSE-2.0
//
// Unless required by applicable law or agreed to in writing, software
// distributed under the License is distributed on an "AS IS" BASIS,
// WITHOUT WARRANTIES OR CONDITIONS OF ANY KIND, either express or implied.
// See the License for the specific language governing permissions and
// limitations under the License.

// The middleware floor of iscm-bench: the typed messages of iscm_node published
// through rcl from C, no Python, no executor, on a clock_nanosleep loop.
//
// Usage: floor RATE_HZ DEPTH JOINT_STATES_TOPIC NAME,NAME,NAME FLOAT_TOPIC...
// One sensor_msgs/JointState (stamped with the system clock, as ROS time is; one
// position and velocity per name) and one std_msgs/Float64 per FLOAT_TOPIC each
// period, RELIABLE / VOLATILE / KEEP_LAST(DEPTH), as StatePublisher's STATE_QOS.
// ROS_DOMAIN_ID and ROS_AUTOMATIC_DISCOVERY_RANGE are read by rcl_init. SIGINT or
// SIGTERM end it with status 0; anything that fails prints one line and exits 1.

#include <errno.h>
#include <math.h>
#include <signal.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <time.h>

#include <rcl/error_handling.h>
#include <rcl/rcl.h>
#include <rosidl_runtime_c/primitives_sequence_functions.h>
#include <rosidl_runtime_c/string_functions.h>
#include <sensor_msgs/msg/joint_state.h>
#include <std_msgs/msg/float64.h>

#define MAX_JOINTS 16
#define MAX_FLOATS 32

static volatile sig_atomic_t stop_requested = 0;

static void on_signal(int signum)
{
  (void)signum;
  stop_requested = 1;
}

static int fail(const char * what)
{
  fprintf(stderr, "floor: %s: %s\n", what, rcl_get_error_string().str);
  rcl_reset_error();
  return 1;
}

int main(int argc, char ** argv)
{
  if (argc < 5) {
    fprintf(stderr, "usage: floor RATE_HZ DEPTH JOINT_STATES_TOPIC NAME,NAME,... "
      "FLOAT_TOPIC...\n");
    return 1;
  }
  const double rate = atof(argv[1]);
  const int depth = atoi(argv[2]);
  const int float_count = argc - 5;
  if (!(rate > 0.0) || depth < 1 || float_count > MAX_FLOATS) {
    fprintf(stderr, "floor: RATE_HZ = %s, DEPTH = %s: need RATE_HZ > 0, DEPTH >= 1, "
      "at most %d Float64 topics\n", argv[1], argv[2], MAX_FLOATS);
    return 1;
  }
  struct sigaction action;
  memset(&action, 0, sizeof(action));
  action.sa_handler = on_signal;
  sigaction(SIGINT, &action, NULL);
  sigaction(SIGTERM, &action, NULL);

  rcl_allocator_t allocator = rcl_get_default_allocator();
  rcl_init_options_t init_options = rcl_get_zero_initialized_init_options();
  rcl_context_t context = rcl_get_zero_initialized_context();
  rcl_node_t node = rcl_get_zero_initialized_node();
  rcl_node_options_t node_options = rcl_node_get_default_options();
  if (rcl_init_options_init(&init_options, allocator) != RCL_RET_OK) {
    return fail("rcl_init_options_init");
  }
  if (rcl_init(0, NULL, &init_options, &context) != RCL_RET_OK) {
    return fail("rcl_init");
  }
  if (rcl_node_init(&node, "iscm_bench_floor", "", &context, &node_options) != RCL_RET_OK) {
    return fail("rcl_node_init");
  }
  rcl_publisher_options_t options = rcl_publisher_get_default_options();
  options.qos.reliability = RMW_QOS_POLICY_RELIABILITY_RELIABLE;
  options.qos.durability = RMW_QOS_POLICY_DURABILITY_VOLATILE;
  options.qos.history = RMW_QOS_POLICY_HISTORY_KEEP_LAST;
  options.qos.depth = (size_t)depth;

  rcl_publisher_t joint_publisher = rcl_get_zero_initialized_publisher();
  if (rcl_publisher_init(&joint_publisher, &node,
    ROSIDL_GET_MSG_TYPE_SUPPORT(sensor_msgs, msg, JointState), argv[3],
    &options) != RCL_RET_OK)
  {
    return fail(argv[3]);
  }
  rcl_publisher_t float_publishers[MAX_FLOATS];
  for (int i = 0; i < float_count; ++i) {
    float_publishers[i] = rcl_get_zero_initialized_publisher();
    if (rcl_publisher_init(&float_publishers[i], &node,
      ROSIDL_GET_MSG_TYPE_SUPPORT(std_msgs, msg, Float64), argv[5 + i],
      &options) != RCL_RET_OK)
    {
      return fail(argv[5 + i]);
    }
  }

  // The message objects are built once, as StatePublisher keeps its typed ones.
  sensor_msgs__msg__JointState joint_state;
  sensor_msgs__msg__JointState__init(&joint_state);
  char names[1024];
  snprintf(names, sizeof(names), "%s", argv[4]);
  size_t joints = 0;
  char * names_left = names;
  char * name = NULL;
  const char * joint_names[MAX_JOINTS];
  while (joints < MAX_JOINTS && (name = strtok_r(names_left, ",", &names_left)) != NULL) {
    joint_names[joints++] = name;
  }
  if (joints == 0 ||
    !rosidl_runtime_c__String__Sequence__init(&joint_state.name, joints) ||
    !rosidl_runtime_c__double__Sequence__init(&joint_state.position, joints) ||
    !rosidl_runtime_c__double__Sequence__init(&joint_state.velocity, joints))
  {
    fprintf(stderr, "floor: NAME,NAME,... = %s: need 1 to %d joint names\n", argv[4],
      MAX_JOINTS);
    return 1;
  }
  for (size_t j = 0; j < joints; ++j) {
    rosidl_runtime_c__String__assign(&joint_state.name.data[j], joint_names[j]);
  }
  std_msgs__msg__Float64 number;
  std_msgs__msg__Float64__init(&number);

  const long period_ns = (long)(1e9 / rate);
  struct timespec next;
  clock_gettime(CLOCK_MONOTONIC, &next);
  int status = 0;
  for (unsigned long tick = 0; !stop_requested; ++tick) {
    next.tv_nsec += period_ns;
    while (next.tv_nsec >= 1000000000L) {
      next.tv_nsec -= 1000000000L;
      next.tv_sec += 1;
    }
    while (clock_nanosleep(CLOCK_MONOTONIC, TIMER_ABSTIME, &next, NULL) == EINTR &&
      !stop_requested)
    {
    }
    if (stop_requested) {
      break;
    }
    struct timespec woken;
    clock_gettime(CLOCK_MONOTONIC, &woken);
    if ((woken.tv_sec - next.tv_sec) * 1000000000L + (woken.tv_nsec - next.tv_nsec) >
      period_ns)
    {
      next = woken;  // late by more than a period: skip the missed ticks, as a timer does
    }
    struct timespec now;
    clock_gettime(CLOCK_REALTIME, &now);
    joint_state.header.stamp.sec = (int32_t)now.tv_sec;
    joint_state.header.stamp.nanosec = (uint32_t)now.tv_nsec;
    // Some motion, so that no two messages are alike (the cost of a closed form is not
    // what this program measures).
    const double angle = (double)tick / rate;
    for (size_t j = 0; j < joints; ++j) {
      joint_state.position.data[j] = angle + (double)j;
      joint_state.velocity.data[j] = 1.0;
    }
    if (rcl_publish(&joint_publisher, &joint_state, NULL) != RCL_RET_OK) {
      status = fail("rcl_publish");
      break;
    }
    for (int i = 0; i < float_count; ++i) {
      number.data = sin(angle + (double)i);
      if (rcl_publish(&float_publishers[i], &number, NULL) != RCL_RET_OK) {
        status = fail("rcl_publish");
        break;
      }
    }
    if (status != 0) {
      break;
    }
  }

  sensor_msgs__msg__JointState__fini(&joint_state);
  std_msgs__msg__Float64__fini(&number);
  // Teardown errors are ignored: the measurement is over, and SIGINT ends it either way.
  rcl_ret_t teardown = RCL_RET_OK;
  for (int i = 0; i < float_count; ++i) {
    teardown |= rcl_publisher_fini(&float_publishers[i], &node);
  }
  teardown |= rcl_publisher_fini(&joint_publisher, &node);
  teardown |= rcl_node_fini(&node);
  teardown |= rcl_shutdown(&context);
  teardown |= rcl_context_fini(&context);
  teardown |= rcl_init_options_fini(&init_options);
  (void)teardown;
  return status;
}
