within;
model ReachingPerson
  "The reaching person of twin's reaching scenario: the serial-reaction-time task's target stimuli and scoring (the Reacher study, van Sinttruije 2023), one behaviour step per sample"
  import Modelica.Math.Random.Generators.Xorshift128plus;

  // twin's reaching contract (twin fmu contract reaching); map.toml maps the contract's names onto these
  parameter Integer seed(min=0) = 0 "Seed of the random stream; the same seed gives the same behaviour";
  parameter Real control_period(unit="s", min=1e-6) = 0.02 "Duration of one behaviour step; communication steps must be whole multiples of it";
  parameter Integer episode_steps(min=1) = 4000 "Steps in an episode";
  parameter Integer max_target_steps(min=1) = 200 "A target stays up at most this many steps unless touched";
  parameter Integer isi_steps(min=1) = 50 "Inter-stimulus interval between a target and the next, in steps";
  parameter Real p_right(min=0, max=1) = 0.5 "Probability that a target appears at x = +offset from step skew_from_step on";
  parameter Integer skew_from_step(min=-1) = -1 "Step from which x follows p_right (-1: halfway, episode_steps / 2; 0: throughout)";
  parameter Real target_offset(unit="su") = 9 "Distance of the targets from the shoulder along x and along z";
  parameter Real target_height(unit="su") = 9 "Height of the targets above the shoulder";
  parameter Real touch_reward(unit="1") = 1 "Reward for touching a target at its onset";
  parameter Real touch_decay(unit="1") = 0.001 "Touch reward lost per step between onset and touch";
  parameter Real motion_penalty(unit="1") = 0.0001 "Penalty per study unit the hand moves in a step";

  input Boolean touch(start=false) "The robot's hand touches the current target";
  input Real hand_x(unit="su", start=0) "Hand position relative to the shoulder, x (right)";
  input Real hand_y(unit="su", start=0) "Hand position relative to the shoulder, y (up)";
  input Real hand_z(unit="su", start=0) "Hand position relative to the shoulder, z (forward)";

  output Real target_x(unit="su") "Current target relative to the shoulder, x; 0 when no target is shown";
  output Real target_y(unit="su") "Current target relative to the shoulder, y; 0 when no target is shown";
  output Real target_z(unit="su") "Current target relative to the shoulder, z; 0 when no target is shown";
  output Boolean target_present "A target is shown";
  output Real reward(unit="1") "Reward of this step: reward_touch - penalty_motion";
  output Integer targets_presented "Targets shown so far";
  output Integer targets_touched "Targets touched so far";
  output Boolean isi_end "Last step of the inter-stimulus interval, one step before the next target appears";
  output Integer curriculum_phase "Curriculum phase: 1 draws both axes 50-50, 2 draws x with p_right";

protected
  parameter Integer skew_from = if skew_from_step < 0 then div(episode_steps, 2) else skew_from_step
    "The step the x skew starts, skew_from_step resolved";
  discrete Integer isi_left "Steps left in the inter-stimulus interval";
  discrete Integer steps_since_onset "Steps since the current target appeared";
  discrete Integer step_count "Behaviour steps taken";
  discrete Real previous_hand[3] "The hand one step before, su";
  discrete Integer rng[Xorshift128plus.nState] "The random stream (xorshift128+, Modelica Standard Library)";
  discrete Real u "A uniform number on (0, 1)";
  discrete Real reward_touch, penalty_motion;
  discrete Real p_x;

initial algorithm
  assert(p_right >= 0 and p_right <= 1, "p_right must be within [0, 1]");
  assert(target_offset > 0, "target_offset must be positive");
  rng := Xorshift128plus.initialState(localSeed=seed, globalSeed=1);
  // An episode opens with an inter-stimulus interval, so the first centering position is measured like every later one.
  isi_left := isi_steps;
  isi_end := isi_left == 1;
  curriculum_phase := if skew_from > 0 then 1 else 2;
  target_x := 0; target_y := 0; target_z := 0;
  target_present := false;
  steps_since_onset := 0;
  targets_presented := 0;
  targets_touched := 0;
  step_count := 0;
  reward := 0;
  previous_hand := {hand_x, hand_y, hand_z};

algorithm
  // One behaviour step of fmus/UserBehaviour/reaching.c, at the end of every control period.
  when sample(control_period, control_period) then
    reward_touch := 0;
    penalty_motion := motion_penalty*sqrt((hand_x - previous_hand[1])^2 + (hand_y - previous_hand[2])^2
      + (hand_z - previous_hand[3])^2);
    previous_hand := {hand_x, hand_y, hand_z};
    curriculum_phase := if step_count < skew_from then 1 else 2;
    if target_present then
      steps_since_onset := steps_since_onset + 1;
      if touch or steps_since_onset >= max_target_steps then
        if touch then
          reward_touch := touch_reward - touch_decay*steps_since_onset;
          targets_touched := targets_touched + 1;
        end if;
        target_x := 0; target_y := 0; target_z := 0;
        target_present := false;
        steps_since_onset := 0;
        isi_left := isi_steps;
      end if;
    else
      isi_left := isi_left - 1;
      if isi_left <= 0 then
        // One uniform number per axis against the axis's threshold: below it +offset, otherwise -offset.
        p_x := if curriculum_phase == 1 then 0.5 else p_right;
        (u, rng) := Xorshift128plus.random(rng);
        target_x := if u < p_x then target_offset else -target_offset;
        target_y := target_height;
        (u, rng) := Xorshift128plus.random(rng);
        target_z := if u < 0.5 then target_offset else -target_offset;
        target_present := true;
        steps_since_onset := 0;
        targets_presented := targets_presented + 1;
      end if;
    end if;
    isi_end := not target_present and isi_left == 1;
    reward := reward_touch - penalty_motion;
    step_count := step_count + 1;
  end when;

  annotation (experiment(StartTime=0, StopTime=80, Interval=0.02),
    Documentation(info="<html><p>The reaching person of twin's reaching scenario, for twin run reaching --fmu with map.toml. See README.md.</p></html>"));
end ReachingPerson;
