# contactfuse generate / run configuration: every key with its default value.
# Every key is optional; a file with only some of them keeps the rest at these values, and running
# without --config is the same as running with this file. Unknown keys are errors.
# Lengths in metres, angles in radians, forces in newtons, times in seconds.

threads: 0                      # parallel threads for the generators and the integrator; 0 = all cores

integrator:                     # as `contactfuse fuse` (docs/formats.md)
  voxel_size_m: 0.005
  timeout_s: 1.0
  method: cluster               # cluster, centroid or threshold
  # threshold: 0.1              # unset: 0.1 for cluster and centroid, 0.6 for threshold
  merge_radius_m: 0.03          # cluster: pieces whose centroids lie this close are one contact (seed: 0)
  tracking:                     # contact ids and started/moved/ended events (`run --events`)
    enabled: false
    track_radius_m: 0.02        # a contact continues the nearest track this close
    end_after_frames: 1         # a track ends after this many frames without its contact
    move_threshold_m: 0.005     # a moved event beyond this distance from the last reported position
  max_cloud_points: 16777216    # 2^24: a cloud with more points is rejected (RELIABILITY.md, bounded memory)
  max_voxels: 4194304           # 2^22: a cloud that would make the space hold more voxels is rejected
  max_contacts: 1024            # a frame reports the most massive contacts, the rest counted in contacts_dropped

scene:                          # static geometry for the range generator's occlusion rays
  table: true                   # a horizontal table plane
  table_height_m: 0.0           # its z in the robot's root frame
  table_half_size_m: 2.0        # its half extent along x and y
  boxes: []                     # static boxes that are not the object (a shelf): occluders, e.g. [{min: [0.5, -0.3, 0], max: [0.6, 0.3, 0.4]}]

generators:                     # each runs whenever its input is in a sensor frame and enabled is true
  joints_hold_s: 0.5            # a frame without joints: finger_pose and motion use the newest joint state this old or less
  tactile:                      # regular, multi-contact, value / max of the frame (Eq. 4.6)
    enabled: true
    replace: false              # each cloud replaces the generator's earlier entries (rule 7)
    source: tactile
    noise_floor: 0.05           # pad units (docs/sensor_log.md): values at or below this above the baseline are not contacts
    drop_isolated_taxels: true  # drop a taxel above the floor with no neighbour above it (spikes)
    estimate_floor: true        # per-taxel baseline and per-pad noise from contact-free frames (seed: false, noise_floor only)
    floor_sigmas: 5.0           # a taxel counts above baseline + max(5 sigma, noise_floor)
    floor_min_frames: 3         # contact-free frames of a pad before its estimate is used
    floor_window_frames: 100    # the estimate follows the last 100 contact-free frames
    tare_max: 0.25              # in the first frames, a taxel above this (pad units) means the pad is loaded
  force_torque:                 # regular, single-contact 1/n along the line of action (Eq. 4.8-4.9)
    enabled: true
    replace: true               # each cloud replaces the generator's earlier entries (rule 7; seed: false)
    source: force_torque
    force_noise_floor_n: 1.0    # |f| below this: no contact
    box_margin_m: 0.02          # growth of the hand's bounding box, the sampling volume
    sample_step_m: 0.0005       # sample spacing along each family's free coordinate
    surface_tolerance_m: 0.01   # keep samples this close to the hand's sphere model (first value 0.003)
    miss_tolerance_m: 0.03      # no sample that close, but the line passes within this: its nearest approach, on the hand (0: off)
    component_floor: 0.01       # a force component under this fraction of |f| samples no line (Eq. 4.9); (0, 0.577]
    push_only: true             # drop samples where the force would pull the surface (false: seed rule)
    friction_cone_rad: 1.0      # with push_only: keep samples whose force lies within this of the inward normal (pi/2: any push)
    first_entry_only: true      # keep where the line of action first enters the hand (seed: every place on the line)
    entry_gap_m: 0.01           # the first run of samples along the force ends at a gap longer than this
    estimate_bias: true         # the sensor's offset from contact-free readings, taken off each reading (seed: false)
    bias_min_frames: 3          # contact-free readings before the estimate is used
    bias_window_frames: 20      # the offset is the mean of the last this many contact-free readings
    bias_gate_n: 0.5            # a reading within this of the offset is contact-free
    bias_warmup_gate_n: 1.0     # before bias_min_frames, a reading under this is contact-free (a larger offset: tare it first)
    average_steady: true        # a steady contact's readings averaged (seed: false)
    steady_max_frames: 5        # readings in the mean at most
    steady_gate_n: 0.5          # a reading joins the run when its force is this close to the run's mean
    steady_gate_m: 0.03         # and its line of action this close to the mean's
    hand_links: []              # the hand's links; empty = every link below the force-torque sensor
  range:                        # regular, single-contact 1/n on object motion (Eq. 4.10-4.11)
    enabled: true
    replace: true               # each cloud replaces the generator's earlier entries (rule 7; seed: false)
    source: range
    ogm_voxel_m: 0.002          # occupancy grid resolution (seed: 0.001)
    surface_tolerance_m: 0.003  # |distance to the robot| that counts as its surface
    motion_translation_m: 0.002 # T_max: ICP translation that means the object moved (measured; first value 0.005)
    motion_rotation_rad: 0.05   # Θ_max: ICP rotation that means the object moved
    robot_motion_window_s: 0.15 # a motion counts only when the robot moved within this before the cloud (<= 0: off, seed)
    robot_motion_min_m: 0.001   # the robot moved: a sphere centre went this far since the previous cloud
    occupied_threshold: 0.6     # OGM probability that makes a hypothesis on motion
    max_occlusion_m: 0.5        # longest occluded segment behind an object point
    ogm_ray_step_voxels: 0.5    # step along an occlusion ray, in OGM voxel edges; [0.01, 1]
    ogm_one_ray_per_voxel: true # one occlusion ray per OGM voxel of the first view (false: per point, the seed)
    ogm_max_voxels: 16777216    # the OGM's bound (about 115 bytes a voxel): a first view that makes more fails; [1, 2^32]
    ogm_seen_prior: 1.0         # initial P(c) of a voxel holding an object point (seed: 1)
    ogm_occluded_prior: 0.5     # initial P(c) of an occluded voxel (seed: 0.5, no information)
    sensor_inside: 0.0          # virtual contact sensor P(z|c) inside the robot, on motion (Eq. 4.10); [0, 1)
    sensor_surface: 0.9         # P(z|c) on the robot's surface, on motion (Eq. 4.10); [0, 1)
    sensor_still: 0.0           # P(z|c) inside the robot while the object is still; [0, 1)
    sensor_still_surface: 0.0   # P(z|c) on the robot's surface while the object is still (seed: 0; 0.5 = no information)
    hold_contact: true          # keep the last motion's hypotheses while the robot stays on them and the object is still (seed: false)
    motion_reference: anchor    # ICP against: anchor (the cloud of the last detected motion) or previous (seed)
    ogm_follows_object: true    # the OGM moves rigidly with the detected motion (false: seed, it stays)
    share_lambda_m: 0.00025     # hypothesis shares by Eq. 4.5 on the distance outside the robot; 0 = 1/n (seed)
    table_clearance_m: 0.02     # points less than this above the scene's table are dropped first (0: every point, seed)
    cloud_cluster_gap_m: 0.02   # each cloud cut to its largest component joined by steps <= this; 0 = every point (seed)
    icp_max_iterations: 30      # ICP object tracking: iterations at most
    icp_max_correspondence_m: 0.05  # ICP ignores point pairs farther apart
    icp_transformation_epsilon_m2: 1.0e-10  # ICP stops on a step under sqrt(this) m and 1 - cos θ under this; 0: only a zero step
    icp_rotation_epsilon: 0.0   # cos θ of a step at or above which it counts as still; 0 = 1 - the above
    icp_fitness_epsilon: 0.0    # ICP stops when the mean squared pair distance changes by less than this fraction; 0 = off
    links: []                   # robot links of the virtual contact sensor; empty = all
  finger_pose:                  # regular, single-contact 1/n over a deflected compliant finger
    enabled: true
    replace: false              # each cloud replaces the generator's earlier entries (rule 7)
    source: finger_pose
    threshold_rad: 0.05         # deviation from the reference that means contact
    spacing_m: 0.003            # surface sample spacing
  motion:                       # support, predicted robot surface q + (q - q_prev) (Eq. 4.12-4.13)
    enabled: true
    replace: true               # each cloud replaces the generator's earlier entries (rule 7)
    source: motion
    likelihood: 0.3
    spacing_m: 0.005
    links: []                   # links predicted; empty = the hand (links below the force-torque sensor), else all
    leading_only: true          # only the surface that advances along its outward normal (false: the seed's whole surface)
    min_advance_m: 0.001        # an advance under this per frame is encoder noise
    held_joints: []             # joints not extrapolated; empty = the compliant joints (pushed, not moved)
  simulator:                    # support, robot surface touching the object at its perceived pose
    enabled: true
    replace: false              # each cloud replaces the generator's earlier entries (rule 7)
    source: simulator
    likelihood: 0.5
    contact_tolerance_m: 0.004  # robot surface this close to the object counts as touching
    spacing_m: 0.003
    pose_noise_m: 0.0           # σ of Gaussian noise on the perceived position (seed experiment: 0.02)
    noise_seed: 1
    links: []                   # links that can touch; empty = the hand, as for motion
    # mesh: ../objects/box.obj  # unset: the mesh the object_pose records name; relative to this file
    refine:                     # the perceived pose refined on the camera's object cloud (not in the seed)
      enabled: true             # false: the pose as given (the seed)
      start_correspondence_m: 0.06  # first matching radius: 2 cm per axis is 3.5 cm, with room
      final_correspondence_m: 0.006 # smallest matching radius (about twice the camera's noise at 1 m)
      max_iterations: 40
      converged_step_m: 0.00001 # stop when no point moves more than this in a step
      min_points: 30            # fewer matched points at the end: the pose as it was
      min_inlier_fraction: 0.5  # of the cloud, within the final radius at the end
      max_rms_m: 0.004          # residual at the end, above: the pose as it was
      max_points: 600           # the cloud is thinned (every k-th point) to at most this many
  null:                         # null, boxes of the world where no contact can be, every frame
    enabled: true
    replace: false              # each cloud replaces the generator's earlier entries (rule 7)
    source: null_space
    spacing_m: 0.005
    boxes: []                   # e.g. [{min: [-1, -1, -0.5], max: [1, 1, -0.01]}]
    swept: false                # also the space the robot has swept (voxels of spacing_m)
    swept_margin_m: 0.01        # a voxel centre this deep inside the sphere model counts as swept
    swept_links: []             # links that sweep; empty = all
