# /etc/s2c/console.yaml: the configuration of the s2c live console on the
# operator machine, read by the systemd unit
# (/usr/share/s2c/packaging/s2c-console.service):
#   s2c console --config /etc/s2c/console.yaml --lcm URL --store /var/lib/s2c/trials.db
#
# Any key of `s2c config show` may be set here; keys left out keep their
# defaults (printed, with their meaning, by `s2c config show --sections
# console game filter`). Unknown keys and out-of-range values are refused at
# start-up with the file, the key and the value named. --set KEY=VALUE on the
# command line overrides this file. docs/CONSOLE.md (/usr/share/doc/s2c/)
# describes each part. This file is a conffile: an upgrade of the package
# keeps your edits.

console:
  # The robot on the field and the model the human is refereed as (its hull,
  # and the opponent the deploy folder's filter was trained against).
  robot: go2
  opponent: human
  # Control loop rate (Hz): must equal 1 / game.control_dt.
  control_hz: 50
  # Robot or tracker data older than this stops the robot and aborts the round (ms).
  watchdog_ms: 100
  # Operator commands (ARM, START, RESET_ESTOP...) must carry an HMAC with
  # this key: a hardware console refuses to start without one (see "Key
  # file" in CONSOLE.md). Make it once, readable by root only:
  #   sudo sh -c 'umask 077; openssl rand -hex 32 > /etc/s2c/console.key'
  # The unit hands it to the service as a systemd credential
  # (LoadCredential=, then --set console.key_file=$CREDENTIALS_DIRECTORY/...),
  # so this path is the one a console started by hand (as root) reads.
  key_file: /etc/s2c/console.key
  # The methods the operator can arm: a folder made by `s2c deploy`
  # (manifest.json, policies/, filter/), e.g. /var/lib/s2c/deploy. Empty:
  # the built-in scripted methods only.
  deploy_dir: ""
  # Per-round LCM logs, exports and background jobs; empty: logs/, exports/
  # and jobs/ beside the trial store (/var/lib/s2c under the unit).
  log_dir: ""
  export_dir: ""
  jobs_dir: ""
  # TRACKER_POSE tracker_id of the tracker on the robot's trunk and of the one
  # the human wears.
  robot_tracker: robot
  human_tracker: human
  # ROBOT_STATE foot_force above this counts as a foot in contact.
  foot_contact: 20
  # Operator commands stamped further than this from the console's clock are
  # refused (s); keep the operator machines NTP-synchronized.
  command_window_s: 30

game:
  # The hardware trials play the asymmetric game: the robot attacks or
  # defends (ROLE in ARM: attacker | defender).
  variant: asymmetric
  # One referee step per control step (s): 1 / console.control_hz.
  control_dt: 0.02
  # Round time limit (s).
  episode_s: 10

filter:
  # The filter that guards the deploy folder's filtered methods: qcbf (the
  # Q-CBF projection), latched (the latched value shield), shield or identity
  # (no filter; then no method may be filtered).
  kind: qcbf
  # Q-CBF: certify Q^(x,u) >= kappa V(x); gradient steps and bisections.
  kappa: 0.9
  steps: 25
  bisections: 12
