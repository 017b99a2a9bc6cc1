"""Every [P]/[P~] entry of the reference test files the issues name -> the pytest node ids
that port it (spec-validation-and-tests.md section 5, and spec-core-pipeline.md section 17).

Each value is (tag, node ids, note): the tag is the catalogue's P, P~ or J (seed for section 17).
A note starting "new" marks a port written in tests/ported/; one
starting "deviation" marks where Physics Core deliberately differs; "not ported:" says why an entry
has no port. Edit this file, then run ``python tests/reference_map/build_doc.py``."""

from __future__ import annotations

MAP: dict[str, dict[str, tuple[str, list[str], str]]] = {
    'PhysicsValidationTest': {
        'physicsCoreMeetsEveryAcceptanceCriterion': (
            'P',
            [
                'tests/simulation/test_validator.py::test_every_scenario_passes_on_the_reference_robot_with_the_default_seed',
                'tests/simulation/test_validator.py::test_the_report_keeps_the_reference_format',
            ],
            'the nine and five guards the reference lacks: 14/14',
        ),
        'theValidationIsDeterministic': (
            'P',
            [
                'tests/simulation/test_validator.py::test_the_validation_is_deterministic',
            ],
            'exactly equal metric maps',
        ),
        'aDifferentSeedStillPasses': (
            'P',
            [
                'tests/ported/test_physics_validation.py::test_a_different_seed_still_passes',
                'tests/simulation/test_validator.py::test_other_robots_and_seeds_pass',
            ],
            'new: seed 4242 was not run',
        ),
        'theSimulatorRespectsItsOwnTractionLimit': (
            'P',
            [
                'tests/simulation/test_robot.py::test_the_simulator_respects_its_own_traction_limit',
            ],
            '',
        ),
        'slipMakesTheWheelsOverReportAndDriftsTheOdometry': (
            'P',
            [
                'tests/simulation/test_robot.py::test_slip_makes_the_wheels_over_report_and_drifts_the_odometry',
            ],
            '0.025659 and 2.3538 m pinned to 1e-4',
        ),
        'aPerfectVisionCorrectionRemovesTheDrift': (
            'P',
            [
                'tests/simulation/test_robot.py::test_slip_makes_the_wheels_over_report_and_drifts_the_odometry',
            ],
            'the correction is the last step of the drift test: 2.3538 m then 0 (1e-9)',
        ),
        'theWheelRadiusErrorShowsUpInTheReportedSpeed': (
            'P',
            [
                'tests/simulation/test_robot.py::test_the_wheel_radius_error_shows_in_the_reported_speed',
            ],
            '2.99926 / 3.14917 to 1e-5',
        ),
        'perModuleBiasIsIndependentOfUniformGripLoss': (
            'P',
            [
                'tests/ported/test_physics_validation.py::test_per_module_bias_is_independent_of_uniform_grip_loss',
                'tests/simulation/test_robot.py::test_a_module_bias_reaches_that_module_only_and_not_the_chassis_speeds',
            ],
            'new: the before/after delta; the old test pins absolute speeds, noise-free',
        ),
        'anExternalPushIsNotLimitedByTraction': (
            'P',
            [
                'tests/simulation/test_robot.py::test_a_push_is_not_limited_by_traction_and_the_wheels_skid_through_it',
            ],
            '|a| 20 then 1.6',
        ),
        'resetReturnsTheSimulationToTheOrigin': (
            'P',
            [
                'tests/simulation/test_robot.py::test_reset_returns_to_the_start_and_clears_faults',
            ],
            'exact equality, tighter than 1e-12',
        ),
    },
    'DisturbanceAndCollisionTest': {
        'aRobotDoingWhatItsWheelsSayHasNoDisturbance': (
            'P',
            [
                'tests/core/test_disturbance.py::test_a_robot_doing_what_its_wheels_say_has_no_disturbance',
            ],
            '',
        ),
        'spinningWheelsShowUpAsAResidualAgainstTheDirectionOfTravel': (
            'P',
            [
                'tests/core/test_disturbance.py::test_spinning_wheels_show_up_as_a_residual_against_the_direction_of_travel',
            ],
            '',
        ),
        'anImpactShowsUpAsAccelerationTheWheelsNeverCommanded': (
            'P',
            [
                'tests/core/test_disturbance.py::test_an_impact_shows_up_as_acceleration_the_wheels_never_commanded',
            ],
            '',
        ),
        'nullAccelerationsAreTreatedAsZeroRatherThanThrowing': (
            'P',
            [
                'tests/core/test_disturbance.py::test_null_accelerations_are_treated_as_zero_rather_than_throwing',
            ],
            '',
        ),
        'smoothingStopsOneNoisyFrameFromDominating': (
            'P',
            [
                'tests/core/test_disturbance.py::test_smoothing_stops_one_noisy_frame_from_dominating',
            ],
            '',
        ),
        'aCollisionNeedsToPersistBeforeItFires': (
            'P',
            [
                'tests/core/test_disturbance.py::test_a_collision_needs_to_persist_before_it_fires',
            ],
            '',
        ),
        'aSingleNoisyFrameNeverFires': (
            'P',
            [
                'tests/core/test_disturbance.py::test_a_single_noisy_frame_never_fires',
            ],
            '',
        ),
        'theEventReportsThePeakOfTheImpactNotTheFirstFrameOverThreshold': (
            'P',
            [
                'tests/core/test_disturbance.py::test_the_event_reports_the_peak_of_the_impact_not_the_first_frame_over_threshold',
            ],
            '',
        ),
        'oneCollisionIsReportedOnceNotEveryLoopItRingsFor': (
            'P',
            [
                'tests/core/test_disturbance.py::test_one_collision_is_reported_once_not_every_loop_it_rings_for',
            ],
            '',
        ),
        'secondsSinceLastEventIsInfiniteUntilOneHappens': (
            'P',
            [
                'tests/core/test_disturbance.py::test_seconds_since_last_event_is_infinite_until_one_happens',
            ],
            '',
        ),
        'hardButLegalBrakingDoesNotCountAsACollision': (
            'P',
            [
                'tests/core/test_disturbance.py::test_hard_but_legal_braking_does_not_count_as_a_collision',
            ],
            '',
        ),
        'resetClearsTheDetectorAndTheResidual': (
            'P',
            [
                'tests/core/test_disturbance.py::test_reset_clears_the_detector_and_the_residual',
            ],
            '',
        ),
        'badConfigurationIsRejected': (
            'P~',
            [
                'tests/core/test_disturbance.py::test_bad_configuration_is_rejected',
            ],
            'IAE/ISE -> ValueError/ConfigurationError',
        ),
    },
    'PhysicsIntegrationTest': {
        'aConfidentVelocityObservationPullsTheEstimateTowardItAndTightensIt': (
            'P',
            [
                'tests/core/test_integration.py::test_a_confident_velocity_observation_pulls_the_estimate_toward_it_and_tightens_it',
            ],
            '',
        ),
        'aVagueObservationBarelyMovesTheEstimate': (
            'P',
            [
                'tests/core/test_integration.py::test_a_vague_observation_barely_moves_the_estimate',
            ],
            '',
        ),
        'fusionFollowsTheInverseVarianceFormulaExactly': (
            'P',
            [
                'tests/core/test_integration.py::test_fusion_follows_the_inverse_variance_formula_exactly',
            ],
            '',
        ),
        'theBenefitOfAnObservationDecaysAsTheRobotKeepsMoving': (
            'P',
            [
                'tests/core/test_integration.py::test_the_benefit_of_an_observation_decays_as_the_robot_keeps_moving',
            ],
            '',
        ),
        'observationsBeforeTheFirstUpdateAreRejected': (
            'P',
            [
                'tests/core/test_integration.py::test_observations_before_the_first_update_are_rejected',
            ],
            '',
        ),
        'physicsCoreRoutesAVelocityObservationIntoTheEstimator': (
            'P',
            [
                'tests/core/test_integration.py::test_physics_core_routes_a_velocity_observation_into_the_estimator',
            ],
            '',
        ),
        'aRangeObservationReportsHowFarTheEstimateIsOut': (
            'P',
            [
                'tests/ported/test_physics_integration.py::test_a_range_observation_reports_how_far_the_estimate_is_out',
            ],
            'new',
        ),
        'aBearingObservationWrapsItsResidualAcrossTheDiscontinuity': (
            'P',
            [
                'tests/ported/test_physics_integration.py::test_a_bearing_observation_wraps_its_residual_across_the_discontinuity',
            ],
            'new',
        ),
        'aBearingResidualIsZeroWhenTheEstimateAgrees': (
            'P',
            [
                'tests/ported/test_physics_integration.py::test_a_bearing_residual_is_zero_when_the_estimate_agrees',
            ],
            'new',
        ),
        'aContactObservationConstrainsOneAxisOnly': (
            'P',
            [
                'tests/ported/test_physics_integration.py::test_a_contact_observation_constrains_one_axis_only',
            ],
            'new',
        ),
        'everyObservationRejectsAnImpossibleUncertainty': (
            'P~',
            [
                'tests/ported/test_physics_integration.py::test_every_observation_rejects_an_impossible_uncertainty',
            ],
            'new; IAE -> ValueError',
        ),
        'aConfidentPlantedRobotIsNotLimitedAtAll': (
            'P',
            [
                'tests/ported/test_physics_integration.py::test_a_confident_planted_robot_is_not_limited_at_all',
                'tests/planning/test_constraints.py::test_a_confident_planted_robot_gets_full_speed',
            ],
            'new: against a real core with a fix; the old test uses a snapshot',
        ),
        'aRobotThatHasNotSeenATagInAgesIsSlowedDown': (
            'P',
            [
                'tests/planning/test_constraints.py::test_with_the_real_core_no_absolute_fix_ever_means_caution_that_names_confidence',
            ],
            '',
        ),
        'slippingWheelsReduceTheSpeedScale': (
            'P',
            [
                'tests/ported/test_physics_integration.py::test_slipping_wheels_reduce_the_speed_scale',
                'tests/planning/test_constraints.py::test_with_the_real_core_slipping_modules_lower_the_scale',
            ],
            'new: all modules +2 for 6 loops with fixes; the old test uses another slip pattern',
        ),
        'raisingTheElevatorTightensTheAccelerationLimit': (
            'P',
            [
                'tests/planning/test_constraints.py::test_raising_an_elevator_lowers_the_acceleration_cap_and_shows_in_the_tip_margin',
            ],
            '',
        ),
        'theSpeedScaleNeverFallsBelowItsFloor': (
            'P',
            [
                'tests/planning/test_constraints.py::test_a_lost_estimate_drops_to_the_minimum_scale_and_only_then_can_reach_zero',
            ],
            '',
        ),
        'replayingTheSameSamplesTwiceGivesIdenticalResults': (
            'P',
            [
                'tests/core/test_integration.py::test_replaying_the_same_samples_twice_gives_identical_results',
                'tests/replay/test_physics_replay.py::test_the_same_samples_twice_give_identical_numbers_and_fresh_cores',
            ],
            'bit for bit, tighter than 1e-15',
        ),
        'replayReportsWhatHappenedAcrossTheRun': (
            'P',
            [
                'tests/replay/test_physics_replay.py::test_the_reference_summary_and_comparison_lines',
                'tests/core/test_integration.py::test_twelve_samples_at_three_metres_per_second',
            ],
            'the whole describe() line, peak speed 3.0 (0.01)',
        ),
        'aCounterfactualShowsWhatADifferentConfigurationWouldHaveDone': (
            'P',
            [
                'tests/replay/test_physics_replay.py::test_the_reference_summary_and_comparison_lines',
            ],
            '0.99 vs 0.60, the whole compare_to() line',
        ),
        'aTransformCanRemoveASensorToSeeWhatItWasWorth': (
            'P',
            [
                'tests/replay/test_physics_replay.py::test_a_transform_removes_the_accelerometer',
                'tests/core/test_integration.py::test_removing_the_imu_leaves_no_disturbance',
            ],
            'analysis[11] 0 (1e-12)',
        ),
        'anInjectedDifferentialSlipIsDetectedAndClearsWhenItStops': (
            'P',
            [
                'tests/core/test_integration.py::test_an_injected_differential_slip_is_detected_and_clears_when_it_stops',
                'tests/replay/test_physics_replay.py::test_an_injected_differential_slip_is_detected_and_clears_when_it_stops',
            ],
            'the replay one goes through DisturbanceInjector.slip_module(2, 2.5)',
        ),
        'uniformSlipIsInvisibleToModuleScoringButShowsUpAgainstTheImu': (
            'P',
            [
                'tests/core/test_integration.py::test_uniform_slip_is_invisible_to_module_scoring_but_shows_up_against_the_imu',
            ],
            'wheel speeds built directly, not through set_wheel_speed_bias',
        ),
        'anInjectedImpactBecomesACollision': (
            'P',
            [
                'tests/core/test_integration.py::test_an_injected_impact_becomes_a_collision',
                'tests/replay/test_physics_replay.py::test_an_injected_impact_becomes_one_collision',
            ],
            '',
        ),
        'anInjectorWithNothingConfiguredChangesNothing': (
            'P',
            [
                'tests/simulation/test_injector.py::test_an_empty_or_disabled_injector_returns_the_same_sample',
            ],
            'returns the same object',
        ),
        'badConfigurationIsRejected': (
            'P~',
            [
                'tests/planning/test_constraints.py::test_bad_configuration_is_rejected',
                'tests/replay/test_physics_replay.py::test_nothing_to_replay_is_refused',
                'tests/simulation/test_injector.py::test_module_slip_touches_that_module_only_and_repeats_add_up',
            ],
            'ISE/IAE -> ConfigurationError/ValueError',
        ),
    },
    'PhysicsCoreTest': {
        'aFreshCoreReportsThatItIsNotRunningYet': (
            'P',
            [
                'tests/core/test_physics_core.py::test_a_fresh_core_reports_that_it_is_not_running_yet',
            ],
            '',
        ),
        'oneUpdateProducesAFusedStateAndAHealthyCore': (
            'P',
            [
                'tests/core/test_physics_core.py::test_one_update_produces_a_fused_state_and_a_healthy_core',
            ],
            '',
        ),
        'healthGoesStaleWhenUpdatesStop': (
            'P',
            [
                'tests/core/test_physics_core.py::test_health_goes_stale_when_updates_stop',
            ],
            '',
        ),
        'aSlippingModuleReachesTheAnalysisAndCostsConfidence': (
            'P',
            [
                'tests/core/test_physics_core.py::test_a_slipping_module_reaches_the_analysis_and_costs_confidence',
            ],
            'also pins 0.83193 / 0.20798 / 0.5272 (seed 5)',
        ),
        'anImpactBecomesACollisionEventInTheAnalysis': (
            'P',
            [
                'tests/core/test_physics_core.py::test_an_impact_becomes_a_collision_event_in_the_analysis',
            ],
            '',
        ),
        'withoutAnAccelerometerDiagnosticsStayQuietButEstimationKeepsWorking': (
            'P',
            [
                'tests/core/test_physics_core.py::test_without_an_accelerometer_diagnostics_stay_quiet_but_estimation_keeps_working',
            ],
            '',
        ),
        'aGapInAccelerometerDataDoesNotFakeAHugeWheelAcceleration': (
            'P',
            [
                'tests/core/test_physics_core.py::test_a_gap_in_accelerometer_data_does_not_fake_a_huge_wheel_acceleration',
            ],
            '',
        ),
        'theMinimalProfileSkipsSlipAndDiagnostics': (
            'P',
            [
                'tests/core/test_physics_core.py::test_the_minimal_profile_skips_slip_and_diagnostics',
            ],
            '',
        ),
        'aTeleportingVisionFrameIsRejectedRatherThanBelieved': (
            'P',
            [
                'tests/core/test_physics_core.py::test_a_teleporting_vision_frame_is_rejected_rather_than_believed',
            ],
            '',
        ),
        'anAcceptedVisionFrameRestoresConfidenceWithoutMovingThePose': (
            'P',
            [
                'tests/core/test_physics_core.py::test_an_accepted_vision_frame_restores_confidence_without_moving_the_pose',
            ],
            '',
        ),
        'aVelocityObservationIsOnlyAcceptedOnceThereIsAnEstimateToFuseWith': (
            'P',
            [
                'tests/core/test_physics_core.py::test_a_velocity_observation_is_only_accepted_once_there_is_an_estimate_to_fuse_with',
            ],
            '',
        ),
        'theLaunchStateLeadsTheRobotByTheConfiguredReleaseDelay': (
            'P',
            [
                'tests/core/test_physics_core.py::test_the_launch_state_leads_the_robot_by_the_configured_release_delay',
            ],
            'also pins the 1.1176 m miss radius',
        ),
        'tractionAndTippingUsageComeOutOfTheModel': (
            'P',
            [
                'tests/core/test_physics_core.py::test_traction_and_tipping_usage_come_out_of_the_model',
            ],
            '',
        ),
        'physicsCoreSatisfiesTheRobotStateSourceContract': (
            'P~',
            [
                'tests/core/test_physics_core.py::test_physics_core_satisfies_the_robot_state_source_contract',
            ],
            'covariance as a numpy array',
        ),
        'resetClearsEverything': (
            'P',
            [
                'tests/core/test_physics_core.py::test_reset_clears_everything_but_the_rejection_count',
            ],
            '',
        ),
        'updateWithoutSourcesTellsYouWhichOnesAreMissing': (
            'J',
            [],
            'not ported: [J] pull-mode update() with suppliers; the daemon is push-only (samples arrive over NT), so there is no pose source to be missing',
        ),
        'badConfigurationIsRejected': (
            'P~',
            [
                'tests/core/test_physics_core.py::test_bad_configuration_is_rejected',
                'tests/core/test_physics_core.py::test_a_core_needs_a_robot_and_a_sample_needs_a_pose',
            ],
            'ISE -> ConfigurationError; there is no clock to pass null (health(now) takes the time)',
        ),
    },
    'PhysicalStateEstimatorTest': {
        'theFirstSampleTakesTheWheelsAtFaceValue': (
            'P',
            [
                'tests/core/test_estimator.py::test_the_first_sample_takes_the_wheels_at_face_value',
            ],
            '',
        ),
        'wheelTrustFallsAsSlipRises': (
            'P',
            [
                'tests/core/test_estimator.py::test_wheel_trust_falls_as_slip_rises',
            ],
            '',
        ),
        'aLongSlipEventuallyReAnchorsToTheWheels': (
            'P',
            [
                'tests/core/test_estimator.py::test_a_long_slip_eventually_re_anchors_to_the_wheels',
            ],
            '',
        ),
        'theSlipBudgetRefillsWhileTheWheelsGrip': (
            'P',
            [
                'tests/core/test_estimator.py::test_the_slip_budget_refills_while_the_wheels_grip',
            ],
            '',
        ),
        'aSlippingWheelIsLargelyIgnoredInFavourOfTheImu': (
            'P',
            [
                'tests/core/test_estimator.py::test_a_slipping_wheel_is_largely_ignored_in_favour_of_the_imu',
            ],
            '',
        ),
        'withNoSlipTheWheelsWinAlmostOutright': (
            'P',
            [
                'tests/core/test_estimator.py::test_with_no_slip_the_wheels_win_almost_outright',
            ],
            '',
        ),
        'withoutAnAccelerometerSlipCannotDownWeightTheWheels': (
            'P',
            [
                'tests/core/test_estimator.py::test_without_an_accelerometer_slip_cannot_down_weight_the_wheels',
            ],
            '',
        ),
        'robotRelativeInputsAreRotatedIntoFieldCoordinates': (
            'P',
            [
                'tests/core/test_estimator.py::test_robot_relative_inputs_are_rotated_into_field_coordinates',
            ],
            '',
        ),
        'confidenceDecaysWithoutAnAbsoluteFixAndRecoversWithOne': (
            'P',
            [
                'tests/core/test_estimator.py::test_confidence_decays_without_an_absolute_fix_and_recovers_with_one',
            ],
            '',
        ),
        'aRobotThatHasNeverSeenATagSaysSo': (
            'P',
            [
                'tests/core/test_estimator.py::test_a_robot_that_has_never_seen_a_tag_says_so',
            ],
            '',
        ),
        'slipCostsConfidenceAndIsNamedAsTheReason': (
            'P',
            [
                'tests/core/test_estimator.py::test_slip_costs_confidence_and_is_named_as_the_reason',
            ],
            '',
        ),
        'uncertaintyGrowsAsConfidenceFalls': (
            'P',
            [
                'tests/core/test_estimator.py::test_uncertainty_grows_as_confidence_falls',
            ],
            '',
        ),
        'aLongGapRestartsFromTheWheelsRatherThanIntegratingAcrossIt': (
            'P',
            [
                'tests/core/test_estimator.py::test_a_long_gap_restarts_from_the_wheels_rather_than_integrating_across_it',
            ],
            '',
        ),
        'sensorDisagreementIsReportedForCalibrationHunting': (
            'P',
            [
                'tests/core/test_estimator.py::test_sensor_disagreement_is_reported_for_calibration_hunting',
            ],
            '',
        ),
        'poseIsPassedThroughUntouched': (
            'P',
            [
                'tests/core/test_estimator.py::test_pose_is_passed_through_untouched',
            ],
            '',
        ),
        'resetReturnsItToTheUnknownState': (
            'P',
            [
                'tests/core/test_estimator.py::test_reset_returns_it_to_the_unknown_state',
            ],
            '',
        ),
        'badConfigurationIsRejected': (
            'P~',
            [
                'tests/core/test_estimator.py::test_bad_configuration_is_rejected',
            ],
            'ISE -> ConfigurationError',
        ),
    },
    'SlipEstimatorTest': {
        'aCleanlyRollingRobotScoresZero': (
            'P',
            [
                'tests/core/test_slip.py::test_a_cleanly_rolling_robot_scores_zero',
            ],
            '',
        ),
        'oneSpinningWheelShowsUpAsPeakButBarelyMovesTheMean': (
            'P',
            [
                'tests/core/test_slip.py::test_one_spinning_wheel_shows_up_as_peak_but_barely_moves_the_mean',
            ],
            '',
        ),
        'allFourWheelsSpinningSaturatesTheMeanToo': (
            'P',
            [
                'tests/core/test_slip.py::test_all_four_wheels_spinning_saturates_the_mean_too',
            ],
            '',
        ),
        'slipScalesLinearlyUpToTheThreshold': (
            'P',
            [
                'tests/core/test_slip.py::test_slip_scales_linearly_up_to_the_threshold',
            ],
            '',
        ),
        'detectionIsSuppressedBelowTheMinimumSpeed': (
            'P',
            [
                'tests/core/test_slip.py::test_detection_is_suppressed_below_the_minimum_speed',
            ],
            '',
        ),
        'aModuleStillRotatingTowardItsSetpointIsNotMistakenForSlip': (
            'P',
            [
                'tests/core/test_slip.py::test_a_module_still_rotating_toward_its_setpoint_is_not_mistaken_for_slip',
            ],
            '',
        ),
        'smoothingMakesASingleNoisyFrameLessThanConclusive': (
            'P',
            [
                'tests/core/test_slip.py::test_smoothing_makes_a_single_noisy_frame_less_than_conclusive',
            ],
            '',
        ),
        'resetClearsScores': (
            'P',
            [
                'tests/core/test_slip.py::test_reset_clears_scores',
            ],
            '',
        ),
        'badConfigurationAndMismatchedModuleCountsAreRejected': (
            'P~',
            [
                'tests/core/test_slip.py::test_bad_configuration_is_rejected',
                'tests/core/test_slip.py::test_mismatched_module_counts_are_rejected',
            ],
            'ISE/IAE -> ConfigurationError/ValueError; module positions replace the kinematics object',
        ),
    },
    'PhysicsDiagnosticsTest': {
        'aResidualThatSwingsBothWaysIsCalledNoise': (
            'P',
            [
                'tests/diagnostics/test_physics_diagnostics.py::test_a_residual_that_swings_both_ways_is_called_noise',
            ],
            '',
        ),
        'aSmallConsistentOffsetIsCalledBiasEvenThoughItIsSmallerThanTheNoise': (
            'P',
            [
                'tests/diagnostics/test_physics_diagnostics.py::test_a_small_consistent_offset_is_called_bias_even_though_it_is_smaller_than_the_noise',
            ],
            '',
        ),
        'anOffsetSmallerThanTheToleranceIsRealButNotWorthReporting': (
            'P',
            [
                'tests/diagnostics/test_physics_diagnostics.py::test_an_offset_smaller_than_the_tolerance_is_real_but_not_worth_reporting',
            ],
            '',
        ),
        'noVerdictIsGivenFromAHandfulOfSamples': (
            'P',
            [
                'tests/diagnostics/test_physics_diagnostics.py::test_no_verdict_is_given_from_a_handful_of_samples',
            ],
            '',
        ),
        'theRecentMeanFollowsAModelThatStartsBeingWrongPartWayThrough': (
            'P',
            [
                'tests/diagnostics/test_physics_diagnostics.py::test_the_recent_mean_follows_a_model_that_starts_being_wrong_part_way_through',
            ],
            '',
        ),
        'nonFiniteResidualsAreIgnoredRatherThanPoisoningTheStatistics': (
            'P',
            [
                'tests/diagnostics/test_physics_diagnostics.py::test_non_finite_residuals_are_ignored_rather_than_poisoning_the_statistics',
            ],
            '',
        ),
        'resettingClearsTheMonitor': (
            'P',
            [
                'tests/diagnostics/test_physics_diagnostics.py::test_resetting_clears_the_monitor',
            ],
            '',
        ),
        'aFreelyRunningMechanismIsFine': (
            'P',
            [
                'tests/diagnostics/test_physics_diagnostics.py::test_a_freely_running_mechanism_is_fine',
            ],
            '',
        ),
        'aStartupCurrentSpikeDoesNotTripIt': (
            'P',
            [
                'tests/diagnostics/test_physics_diagnostics.py::test_a_startup_current_spike_does_not_trip_it',
            ],
            '',
        ),
        'aSustainedStallWithNoPieceIsAJam': (
            'P',
            [
                'tests/diagnostics/test_physics_diagnostics.py::test_a_sustained_stall_with_no_piece_is_a_jam',
            ],
            '',
        ),
        'theSameSignalsWithAPieceHeldAreASuccessfulIntake': (
            'P',
            [
                'tests/diagnostics/test_physics_diagnostics.py::test_the_same_signals_with_a_piece_held_are_a_successful_intake',
            ],
            '',
        ),
        'withNoPieceSensorItReportsTheStallWithoutGuessingWhy': (
            'P',
            [
                'tests/diagnostics/test_physics_diagnostics.py::test_with_no_piece_sensor_it_reports_the_stall_without_guessing_why',
            ],
            '',
        ),
        'aMechanismNotBeingCommandedIsNeverStalled': (
            'P',
            [
                'tests/diagnostics/test_physics_diagnostics.py::test_a_mechanism_not_being_commanded_is_never_stalled',
            ],
            '',
        ),
        'clearingTheStallReturnsItToOk': (
            'P',
            [
                'tests/diagnostics/test_physics_diagnostics.py::test_clearing_the_stall_returns_it_to_ok',
            ],
            '',
        ),
        'thePatternOfResidualsSeparatesTwoCausesThatLookAlike': (
            'P',
            [
                'tests/diagnostics/test_physics_diagnostics.py::test_the_pattern_of_residuals_separates_two_causes_that_look_alike',
            ],
            '',
        ),
        'aContradictedCauseIsPenalisedAndSaysWhy': (
            'P',
            [
                'tests/diagnostics/test_physics_diagnostics.py::test_a_contradicted_cause_is_penalised_and_says_why',
            ],
            '',
        ),
        'nothingIsReportedWhenEveryResidualLooksLikeNoise': (
            'P',
            [
                'tests/diagnostics/test_physics_diagnostics.py::test_nothing_is_reported_when_every_residual_looks_like_noise',
            ],
            '',
        ),
        'aCauseWhoseEvidenceIsAllPresentOutranksOneOnlyHalfSupported': (
            'P',
            [
                'tests/diagnostics/test_physics_diagnostics.py::test_a_cause_whose_evidence_is_all_present_outranks_one_only_half_supported',
            ],
            '',
        ),
        'severityDoesNotInflateTheScoreOnceAResidualIsClearlyBiased': (
            'P',
            [
                'tests/diagnostics/test_physics_diagnostics.py::test_severity_does_not_inflate_the_score_once_a_residual_is_clearly_biased',
            ],
            '',
        ),
        'badConfigurationIsRejected': (
            'P~',
            [
                'tests/diagnostics/test_physics_diagnostics.py::test_bad_configuration_is_rejected',
            ],
            'ISE/IAE -> ConfigurationError/ValueError',
        ),
    },
    'PhysicsModelTest': {
        'tractionLimitIsMuTimesGravityAndDoesNotDependOnMass': (
            'P',
            [
                'tests/core/test_models.py::test_traction_limit_is_mu_times_gravity_and_does_not_depend_on_mass',
            ],
            '',
        ),
        'aLowRobotIsTractionLimitedAndATallOneIsTippingLimited': (
            'P',
            [
                'tests/core/test_models.py::test_a_low_robot_is_traction_limited_and_a_tall_one_is_tipping_limited',
            ],
            '',
        ),
        'stoppingDistanceAndMaxSpeedAreInverses': (
            'P',
            [
                'tests/core/test_models.py::test_stopping_distance_and_max_speed_are_inverses',
            ],
            '',
        ),
        'brakingGentlyTakesProportionallyMoreRoom': (
            'P',
            [
                'tests/core/test_models.py::test_braking_gently_takes_proportionally_more_room',
            ],
            '',
        ),
        'tractionUsageReadsOneAtTheLimitAndAboveOneBeyondIt': (
            'P',
            [
                'tests/core/test_models.py::test_traction_usage_reads_one_at_the_limit_and_above_one_beyond_it',
            ],
            '',
        ),
        'accelerationFromForceIsClippedAtWhatTheCarpetCanTransmit': (
            'P',
            [
                'tests/core/test_models.py::test_acceleration_from_force_is_clipped_at_what_the_carpet_can_transmit',
            ],
            '',
        ),
        'momentOfInertiaIsEstimatedFromTheFootprintUnlessMeasured': (
            'P',
            [
                'tests/core/test_models.py::test_moment_of_inertia_is_estimated_from_the_footprint_unless_measured',
            ],
            '',
        ),
        'tippingLeverArmUsesTheShorterFootprintDimension': (
            'P',
            [
                'tests/core/test_models.py::test_tipping_lever_arm_uses_the_shorter_footprint_dimension',
            ],
            '',
        ),
        'massInPoundsConvertsToKilograms': (
            'P',
            [
                'tests/core/test_models.py::test_mass_in_pounds_converts_to_kilograms',
            ],
            '',
        ),
        'missingOrNonsensicalModelValuesAreRejected': (
            'P~',
            [
                'tests/core/test_models.py::test_missing_or_nonsensical_model_values_are_rejected',
                'tests/ported/test_physics_model.py::test_a_drivetrain_model_without_a_robot_model_is_rejected',
            ],
            'new: DrivetrainModel(None) was not asserted',
        ),
    },
    'ModelUncertaintyTest': {
        'massUncertaintyDoesNotAffectTheTractionLimitAtAll': (
            'P',
            [
                'tests/models/test_model_uncertainty.py::test_mass_uncertainty_does_not_affect_the_traction_limit_at_all',
            ],
            '',
        ),
        'frictionUncertaintyMapsOneForOneOntoTheTractionLimit': (
            'P',
            [
                'tests/models/test_model_uncertainty.py::test_friction_uncertainty_maps_one_for_one_onto_the_traction_limit',
            ],
            '',
        ),
        'massUncertaintyDoesAffectTheTractionForce': (
            'P',
            [
                'tests/models/test_model_uncertainty.py::test_mass_uncertainty_does_affect_the_traction_force',
            ],
            '',
        ),
        'centerOfMassHeightDominatesTheTippingLimit': (
            'P',
            [
                'tests/models/test_model_uncertainty.py::test_center_of_mass_height_dominates_the_tipping_limit',
            ],
            '',
        ),
        'aTractionLimitedRobotIsLimitedByFrictionInstead': (
            'P',
            [
                'tests/models/test_model_uncertainty.py::test_a_traction_limited_robot_is_limited_by_friction_instead',
            ],
            '',
        ),
        'aTippingLimitedRobotTakesItsUncertaintyFromTheTippingLimit': (
            'P',
            [
                'tests/models/test_model_uncertainty.py::test_a_tipping_limited_robot_takes_its_uncertainty_from_the_tipping_limit',
            ],
            '',
        ),
        'stoppingDistanceInheritsTheRelativeErrorOfTheAccelerationLimit': (
            'P',
            [
                'tests/models/test_model_uncertainty.py::test_stopping_distance_inherits_the_relative_error_of_the_acceleration_limit',
            ],
            '',
        ),
        'perfectMeasurementsGivePerfectLimits': (
            'P',
            [
                'tests/models/test_model_uncertainty.py::test_perfect_measurements_give_perfect_limits',
            ],
            '',
        ),
        'theReportNamesEveryLimitAndWhatIsDrivingIt': (
            'P',
            [
                'tests/models/test_model_uncertainty.py::test_the_report_names_every_limit_and_what_is_driving_it',
            ],
            '',
        ),
        'angularAccelerationLimitUsesTheMomentOfInertia': (
            'P',
            [
                'tests/models/test_model_uncertainty.py::test_angular_acceleration_limit_uses_the_moment_of_inertia',
            ],
            '',
        ),
        'aRobotWithMoreInertiaSpinsUpMoreSlowly': (
            'P',
            [
                'tests/models/test_model_uncertainty.py::test_a_robot_with_more_inertia_spins_up_more_slowly',
            ],
            '',
        ),
        'wheelForceFromTorqueUsesTheWheelRadius': (
            'P',
            [
                'tests/models/test_model_uncertainty.py::test_wheel_force_from_torque_uses_the_wheel_radius',
            ],
            '',
        ),
        'torqueBeyondGripStillOnlyDeliversTheTractionLimit': (
            'P',
            [
                'tests/models/test_model_uncertainty.py::test_torque_beyond_grip_still_only_delivers_the_traction_limit',
            ],
            '',
        ),
        'negativeUncertaintiesAreRejected': (
            'P~',
            [
                'tests/models/test_model_uncertainty.py::test_negative_uncertainties_are_rejected',
            ],
            'ISE/IAE -> ConfigurationError/ValueError',
        ),
    },
    'StabilityModelTest': {
        'aStationaryBalancedRobotSitsInTheMiddleOfItsFootprint': (
            'P',
            [
                'tests/models/test_stability_model.py::test_a_stationary_balanced_robot_sits_in_the_middle_of_its_footprint',
            ],
            '',
        ),
        'theZeroMomentPointMovesOppositeTheAcceleration': (
            'P',
            [
                'tests/models/test_stability_model.py::test_the_zero_moment_point_moves_opposite_the_acceleration',
            ],
            '',
        ),
        'theTippingLimitAgreesWithTheClosedFormWhenTheMassIsCentred': (
            'P',
            [
                'tests/models/test_stability_model.py::test_the_tipping_limit_agrees_with_the_closed_form_when_the_mass_is_centred',
            ],
            '',
        ),
        'acceleratingRightAtTheLimitLeavesExactlyNoMargin': (
            'P',
            [
                'tests/models/test_stability_model.py::test_accelerating_right_at_the_limit_leaves_exactly_no_margin',
            ],
            '',
        ),
        'raisingAnElevatorTightensTheTippingLimit': (
            'P',
            [
                'tests/models/test_stability_model.py::test_raising_an_elevator_tightens_the_tipping_limit',
            ],
            '',
        ),
        'anOffsetCenterOfMassMakesTheRobotHarderToTipOneWayThanTheOther': (
            'P',
            [
                'tests/models/test_stability_model.py::test_an_offset_center_of_mass_makes_the_robot_harder_to_tip_one_way_than_the_other',
            ],
            '',
        ),
        'wheelLoadsSumToTheRobotsWeightAndShiftUnderAcceleration': (
            'P',
            [
                'tests/models/test_stability_model.py::test_wheel_loads_sum_to_the_robots_weight_and_shift_under_acceleration',
            ],
            '',
        ),
        'aWheelAtTheTippingLimitCarriesNoLoad': (
            'P',
            [
                'tests/models/test_stability_model.py::test_a_wheel_at_the_tipping_limit_carries_no_load',
            ],
            '',
        ),
        'loadBalanceIsOneWhenPlantedAndFallsAsItLeans': (
            'P',
            [
                'tests/models/test_stability_model.py::test_load_balance_is_one_when_planted_and_falls_as_it_leans',
            ],
            '',
        ),
        'fieldRelativeAccelerationIsRotatedIntoTheRobotFrame': (
            'P',
            [
                'tests/models/test_stability_model.py::test_field_relative_acceleration_is_rotated_into_the_robot_frame',
            ],
            '',
        ),
        'aDegenerateOrNullInputIsHandledRatherThanThrowing': (
            'P',
            [
                'tests/models/test_stability_model.py::test_a_degenerate_or_null_input_is_handled_rather_than_throwing',
            ],
            '',
        ),
        'aRobotWithItsMassOnTheCarpetHasNoTippingLimit': (
            'P',
            [
                'tests/models/test_stability_model.py::test_a_robot_with_its_mass_on_the_carpet_has_no_tipping_limit',
            ],
            '',
        ),
    },
    'ArticulatedModelTest': {
        'aChassisWithNoLinksKeepsItsStaticCenterOfMass': (
            'P',
            [
                'tests/models/test_articulated_model.py::test_a_chassis_with_no_links_keeps_its_static_center_of_mass',
            ],
            '',
        ),
        'raisingAnElevatorRaisesTheWholeRobotsCenterOfMass': (
            'P',
            [
                'tests/models/test_articulated_model.py::test_raising_an_elevator_raises_the_whole_robots_center_of_mass',
            ],
            '',
        ),
        'theCenterOfMassMovesFarEnoughToMatter': (
            'P',
            [
                'tests/models/test_articulated_model.py::test_the_center_of_mass_moves_far_enough_to_matter',
            ],
            '',
        ),
        'aChildLinkRidesOnItsParent': (
            'P',
            [
                'tests/models/test_articulated_model.py::test_a_child_link_rides_on_its_parent',
            ],
            '',
        ),
        'rotatingAnArmSwingsItsCenterOfMassThroughTheCorrectArc': (
            'P',
            [
                'tests/models/test_articulated_model.py::test_rotating_an_arm_swings_its_center_of_mass_through_the_correct_arc',
            ],
            '',
        ),
        'aFieldPoseComposesTheChassisPoseWithTheChain': (
            'P',
            [
                'tests/models/test_articulated_model.py::test_a_field_pose_composes_the_chassis_pose_with_the_chain',
            ],
            '',
        ),
        'aForwardOffsetLinkRotatesWithTheChassis': (
            'P',
            [
                'tests/models/test_articulated_model.py::test_a_forward_offset_link_rotates_with_the_chassis',
            ],
            '',
        ),
        'aFixedLinkContributesMassWithoutMoving': (
            'P',
            [
                'tests/models/test_articulated_model.py::test_a_fixed_link_contributes_mass_without_moving',
            ],
            '',
        ),
        'aLinkNamingAnUnknownParentFallsBackToTheChassisRatherThanVanishing': (
            'P',
            [
                'tests/models/test_articulated_model.py::test_a_link_naming_an_unknown_parent_is_an_error_that_names_it',
            ],
            "deviation (issue 4, docs/mass-tree.md): an unknown child_of is a one-line ConfigurationError naming the link and the parent, not a silent chassis mount; the reference's 53 kg / z 0.6 is therefore not asserted",
        ),
        'linkOrderDoesNotChangeTheAnswer': (
            'P',
            [
                'tests/models/test_articulated_model.py::test_link_order_does_not_change_the_answer',
            ],
            '',
        ),
        'badModelsAreRejected': (
            'P~',
            [
                'tests/models/test_articulated_model.py::test_bad_models_are_rejected',
            ],
            'ISE/IAE -> ConfigurationError/ValueError',
        ),
        'aParentCycleIsRejectedRatherThanLoopingForever': (
            'P~',
            [
                'tests/models/test_articulated_model.py::test_a_parent_cycle_is_rejected_rather_than_looping_forever',
            ],
            'also a two-link cycle',
        ),
    },
    'PhysicsPredictionTest': {
        'openCircuitVoltageIsInferredFromThePresentLoad': (
            'P',
            [
                'tests/planning/test_physics_prediction.py::test_open_circuit_voltage_is_inferred_from_the_present_load',
            ],
            '',
        ),
        'addingLoadSagsTheBusByCurrentTimesResistance': (
            'P',
            [
                'tests/planning/test_physics_prediction.py::test_adding_load_sags_the_bus_by_current_times_resistance',
            ],
            '',
        ),
        'headroomIsWhatIsLeftBeforeTheFloor': (
            'P',
            [
                'tests/planning/test_physics_prediction.py::test_headroom_is_what_is_left_before_the_floor',
            ],
            '',
        ),
        'headroomGoesNegativeRatherThanClampingWhenAlreadyOverdrawn': (
            'P',
            [
                'tests/planning/test_physics_prediction.py::test_headroom_goes_negative_rather_than_clamping_when_already_overdrawn',
            ],
            '',
        ),
        'demandsThatFitTogetherStayInOneWave': (
            'P',
            [
                'tests/planning/test_physics_prediction.py::test_demands_that_fit_together_stay_in_one_wave',
            ],
            '',
        ),
        'demandsThatDoNotFitAreSequencedInTheOrderGiven': (
            'P',
            [
                'tests/planning/test_physics_prediction.py::test_demands_that_do_not_fit_are_sequenced_in_the_order_given',
            ],
            '',
        ),
        'aDemandBiggerThanTheWholeBudgetIsFlaggedRatherThanSequencedAway': (
            'P',
            [
                'tests/planning/test_physics_prediction.py::test_a_demand_bigger_than_the_whole_budget_is_flagged_rather_than_sequenced_away',
            ],
            '',
        ),
        'aTriangularProfileMatchesTheHandCalculation': (
            'P',
            [
                'tests/planning/test_physics_prediction.py::test_a_triangular_profile_matches_the_hand_calculation',
            ],
            '',
        ),
        'aTrapezoidalProfileMatchesTheHandCalculation': (
            'P',
            [
                'tests/planning/test_physics_prediction.py::test_a_trapezoidal_profile_matches_the_hand_calculation',
            ],
            '',
        ),
        'startingWithSpeedAlreadyOnBoardArrivesSooner': (
            'P',
            [
                'tests/planning/test_physics_prediction.py::test_starting_with_speed_already_on_board_arrives_sooner',
            ],
            '',
        ),
        'aRobotTooFastToStopInTheDistanceHasNoProfile': (
            'P',
            [
                'tests/planning/test_physics_prediction.py::test_a_robot_too_fast_to_stop_in_the_distance_has_no_profile',
            ],
            '',
        ),
        'degenerateProfileInputsAreHandled': (
            'P',
            [
                'tests/planning/test_physics_prediction.py::test_degenerate_profile_inputs_are_handled',
            ],
            '',
        ),
        'aComfortableMoveIsReliableAndReportsEveryFigure': (
            'P',
            [
                'tests/planning/test_physics_prediction.py::test_a_comfortable_move_is_reliable_and_reports_every_figure',
            ],
            '',
        ),
        'aTargetTooCloseToStopInIsInfeasibleAndSaysWhy': (
            'P',
            [
                'tests/planning/test_physics_prediction.py::test_a_target_too_close_to_stop_in_is_infeasible_and_says_why',
            ],
            '',
        ),
        'aTallRobotGetsATighterAccelerationLimitAndTakesLonger': (
            'P',
            [
                'tests/planning/test_physics_prediction.py::test_a_tall_robot_gets_a_tighter_acceleration_limit_and_takes_longer',
            ],
            '',
        ),
        'anActionThatWouldBrownOutIsRefused': (
            'P',
            [
                'tests/planning/test_physics_prediction.py::test_an_action_that_would_brown_out_is_refused',
            ],
            '',
        ),
        'aLongMoveWithAnUncertainEstimateIsOnlyModeratelyRisky': (
            'P',
            [
                'tests/planning/test_physics_prediction.py::test_a_long_move_with_an_uncertain_estimate_is_only_moderately_risky',
            ],
            '',
        ),
        'anAlreadyReachedTargetCostsNothing': (
            'P',
            [
                'tests/planning/test_physics_prediction.py::test_an_already_reached_target_costs_nothing',
            ],
            '',
        ),
        'withoutOptionalModelsTheMissingFiguresAreAbsentRatherThanInvented': (
            'P',
            [
                'tests/planning/test_physics_prediction.py::test_without_optional_models_the_missing_figures_are_absent_rather_than_invented',
            ],
            '',
        ),
        'badConfigurationIsRejected': (
            'P~',
            [
                'tests/planning/test_physics_prediction.py::test_bad_configuration_is_rejected',
            ],
            'ISE/IAE -> ConfigurationError/ValueError',
        ),
    },
    'StatePredictorTest': {
        'constantAccelerationMatchesTheTextbookIntegrals': (
            'P',
            [
                'tests/core/test_prediction.py::test_constant_acceleration_matches_the_textbook_integrals',
            ],
            '',
        ),
        'decayingAccelerationPredictsLessMotionThanHoldingItConstant': (
            'P',
            [
                'tests/core/test_prediction.py::test_decaying_acceleration_predicts_less_motion_than_holding_it_constant',
            ],
            '',
        ),
        'decayedAccelerationFollowsTheClosedFormSolution': (
            'P',
            [
                'tests/core/test_prediction.py::test_decayed_acceleration_follows_the_closed_form_solution',
            ],
            '',
        ),
        'overShortHorizonsBothModelsAgreeCloselyEnoughForAShot': (
            'P',
            [
                'tests/core/test_prediction.py::test_over_short_horizons_both_models_agree_closely_enough_for_a_shot',
            ],
            '',
        ),
        'zeroAndNegativeHorizonsReturnTheStartingState': (
            'P~',
            [
                'tests/core/test_prediction.py::test_zero_and_negative_horizons_return_the_starting_state',
            ],
            '`is` identity',
        ),
        'horizonsBeyondTheMaximumAreClampedRatherThanRefused': (
            'P',
            [
                'tests/core/test_prediction.py::test_horizons_beyond_the_maximum_are_clamped_rather_than_refused',
            ],
            '',
        ),
        'headingIntegratesWithTheTurnRate': (
            'P',
            [
                'tests/core/test_prediction.py::test_heading_integrates_with_the_turn_rate',
            ],
            '',
        ),
        'predictionCostsConfidenceAndAddsUncertainty': (
            'P',
            [
                'tests/core/test_prediction.py::test_prediction_costs_confidence_and_adds_uncertainty',
            ],
            '',
        ),
        'launchStateAdvancesTheRobotByTheReleaseDelay': (
            'P',
            [
                'tests/core/test_prediction.py::test_launch_state_advances_the_robot_by_the_release_delay',
            ],
            '',
        ),
        'aVariableDelayAddsToTheConfiguredOne': (
            'P',
            [
                'tests/core/test_prediction.py::test_a_variable_delay_adds_to_the_configured_one',
            ],
            '',
        ),
        'missRadiusGrowsWithFlightTimeAndGatesTheShot': (
            'P',
            [
                'tests/core/test_prediction.py::test_miss_radius_grows_with_flight_time_and_gates_the_shot',
            ],
            '',
        ),
        'anUncertainRobotProducesAWiderMissRadius': (
            'P',
            [
                'tests/core/test_prediction.py::test_an_uncertain_robot_produces_a_wider_miss_radius',
            ],
            '',
        ),
        'badConfigurationIsRejected': (
            'P~',
            [
                'tests/core/test_prediction.py::test_bad_configuration_is_rejected',
            ],
            'deviation: LaunchStatePredictor(predictor=None) uses the default predictor instead of raising (docs/compatibility.md, Smaller differences)',
        ),
        'rotationHelpersOnTheStateBehaveAtAStandstill': (
            'P',
            [
                'tests/core/test_prediction.py::test_rotation_helpers_on_the_state_behave_at_a_standstill',
            ],
            '',
        ),
    },
    'ParameterIdentificationTest': {
        'itRecoversKnownCoefficientsFromCleanData': (
            'P',
            [
                'tests/identification/test_parameter_identification.py::test_it_recovers_known_coefficients_from_clean_data',
            ],
            '',
        ),
        'itStillRecoversThemThroughNoise': (
            'P',
            [
                'tests/identification/test_parameter_identification.py::test_it_still_recovers_them_through_noise',
            ],
            '',
        ),
        'aConstantRegressorLeavesTheFitUnconvinced': (
            'P',
            [
                'tests/identification/test_parameter_identification.py::test_a_constant_regressor_leaves_the_fit_unconvinced',
            ],
            '',
        ),
        'forgettingLetsTheFitFollowAParameterThatChanges': (
            'P',
            [
                'tests/identification/test_parameter_identification.py::test_forgetting_lets_the_fit_follow_a_parameter_that_changes',
            ],
            '',
        ),
        'aNeverForgettingFitResistsALateChange': (
            'P',
            [
                'tests/identification/test_parameter_identification.py::test_a_never_forgetting_fit_resists_a_late_change',
            ],
            '',
        ),
        'seedingSetsTheStartingPointWithoutPinningIt': (
            'P',
            [
                'tests/identification/test_parameter_identification.py::test_seeding_sets_the_starting_point_without_pinning_it',
            ],
            '',
        ),
        'feedforwardGainsAreRecoveredFromSimulatedMotion': (
            'P',
            [
                'tests/identification/test_parameter_identification.py::test_feedforward_gains_are_recovered_from_simulated_motion',
            ],
            '',
        ),
        'anElevatorsGravityTermIsRecoveredToo': (
            'P',
            [
                'tests/identification/test_parameter_identification.py::test_an_elevators_gravity_term_is_recovered_too',
            ],
            '',
        ),
        'anArmsCosineGravityTermIsRecovered': (
            'P',
            [
                'tests/identification/test_parameter_identification.py::test_an_arms_cosine_gravity_term_is_recovered',
            ],
            '',
        ),
        'samplesTooSlowToSignAreRejected': (
            'P',
            [
                'tests/identification/test_parameter_identification.py::test_samples_too_slow_to_sign_are_rejected',
            ],
            '',
        ),
        'noRecommendationIsOfferedUntilTheFitHasSettled': (
            'P',
            [
                'tests/identification/test_parameter_identification.py::test_no_recommendation_is_offered_until_the_fit_has_settled',
            ],
            '',
        ),
        'aConvergedRecommendationDescribesItselfAndTheChange': (
            'P',
            [
                'tests/identification/test_parameter_identification.py::test_a_converged_recommendation_describes_itself_and_the_change',
            ],
            '',
        ),
        'batteryResistanceIsRecoveredFromVaryingLoad': (
            'P',
            [
                'tests/identification/test_parameter_identification.py::test_battery_resistance_is_recovered_from_varying_load',
            ],
            '',
        ),
        'aSteadyLoadCannotIdentifyResistanceNoMatterHowLongItRuns': (
            'P',
            [
                'tests/identification/test_parameter_identification.py::test_a_steady_load_cannot_identify_resistance_no_matter_how_long_it_runs',
            ],
            '',
        ),
        'thePredictedVoltageMatchesTheFittedLine': (
            'P',
            [
                'tests/identification/test_parameter_identification.py::test_the_predicted_voltage_matches_the_fitted_line',
            ],
            '',
        ),
        'resettingClearsEverything': (
            'P',
            [
                'tests/identification/test_parameter_identification.py::test_resetting_clears_everything',
            ],
            '',
        ),
        'badConfigurationIsRejected': (
            'P~',
            [
                'tests/identification/test_parameter_identification.py::test_bad_configuration_is_rejected',
            ],
            'IAE/ISE -> ValueError/ConfigurationError',
        ),
    },
    'ProjectileModelTest': {
        'timeOfFlightIsDistanceOverHorizontalSpeed': (
            'P',
            [
                'tests/models/test_projectile_model.py::test_time_of_flight_is_distance_over_horizontal_speed',
            ],
            '',
        ),
        'aFlatterShotArrivesSooner': (
            'P',
            [
                'tests/models/test_projectile_model.py::test_a_flatter_shot_arrives_sooner',
            ],
            '',
        ),
        'heightFollowsTheParabola': (
            'P',
            [
                'tests/models/test_projectile_model.py::test_height_follows_the_parabola',
            ],
            '',
        ),
        'aSolvedLaunchAngleActuallyLandsOnTheTarget': (
            'P',
            [
                'tests/models/test_projectile_model.py::test_a_solved_launch_angle_actually_lands_on_the_target',
            ],
            '',
        ),
        'theRoundTripHoldsForAFlatTargetToo': (
            'P',
            [
                'tests/models/test_projectile_model.py::test_the_round_trip_holds_for_a_flat_target_too',
            ],
            '',
        ),
        'maxRangeOnFlatGroundIsTheTextbookValueAndTheTwoSolutionsMeetThere': (
            'P',
            [
                'tests/models/test_projectile_model.py::test_max_range_on_flat_ground_is_the_textbook_value_and_the_two_solutions_meet_there',
            ],
            '',
        ),
        'aTargetBeyondRangeHasNoSolution': (
            'P',
            [
                'tests/models/test_projectile_model.py::test_a_target_beyond_range_has_no_solution',
            ],
            '',
        ),
        'raisingTheTargetShortensTheReachableRange': (
            'P',
            [
                'tests/models/test_projectile_model.py::test_raising_the_target_shortens_the_reachable_range',
            ],
            '',
        ),
        'apexHeightMatchesTheClosedForm': (
            'P',
            [
                'tests/models/test_projectile_model.py::test_apex_height_matches_the_closed_form',
            ],
            '',
        ),
        'dragMakesTheSameShotSlowerAndShorterReaching': (
            'P',
            [
                'tests/models/test_projectile_model.py::test_drag_makes_the_same_shot_slower_and_shorter_reaching',
            ],
            '',
        ),
        'aSmallButRealDragStaysCloseToTheParabola': (
            'P',
            [
                'tests/models/test_projectile_model.py::test_a_small_but_real_drag_stays_close_to_the_parabola',
            ],
            '',
        ),
        'aNumericallyDangerousDragCoefficientFallsBackToTheExactParabola': (
            'P',
            [
                'tests/models/test_projectile_model.py::test_a_numerically_dangerous_drag_coefficient_falls_back_to_the_exact_parabola',
            ],
            '',
        ),
        'degenerateShotsReportNoSolutionRatherThanInfinity': (
            'P',
            [
                'tests/models/test_projectile_model.py::test_degenerate_shots_report_no_solution_rather_than_infinity',
            ],
            '',
        ),
        'theAngleSolverRefusesToGuessWhenDragIsModelled': (
            'P~',
            [
                'tests/models/test_projectile_model.py::test_the_angle_solver_refuses_to_guess_when_drag_is_modelled',
            ],
            'UnsupportedOperation -> NoClosedFormError',
        ),
    },
    'spec-core-pipeline §17': {
        'seed 1': (
            'seed',
            [
                'tests/core/test_physics_core.py::test_a_fresh_core_reports_that_it_is_not_running_yet',
            ],
            '',
        ),
        'seed 2': (
            'seed',
            [
                'tests/core/test_physics_core.py::test_the_first_frame_publishes_the_reference_values',
                'tests/core/test_physics_core.py::test_one_update_produces_a_fused_state_and_a_healthy_core',
                'tests/core/test_physics_core.py::test_health_goes_stale_when_updates_stop',
            ],
            '',
        ),
        'seed 3': (
            'seed',
            [
                'tests/core/test_physics_core.py::test_a_fix_at_the_sample_time_gives_full_confidence_and_a_gap_restarts',
            ],
            '',
        ),
        'seed 4': (
            'seed',
            [
                'tests/core/test_estimator.py::test_wheel_trust_falls_as_slip_rises',
                'tests/core/test_estimator.py::test_without_an_accelerometer_slip_cannot_down_weight_the_wheels',
                'tests/core/test_estimator.py::test_a_long_slip_eventually_re_anchors_to_the_wheels',
            ],
            '',
        ),
        'seed 5': (
            'seed',
            [
                'tests/core/test_physics_core.py::test_a_slipping_module_reaches_the_analysis_and_costs_confidence',
            ],
            '0.83193 / 0.20798 / 0.5272',
        ),
        'seed 6': (
            'seed',
            [
                'tests/core/test_physics_core.py::test_the_collision_table_loop_by_loop',
                'tests/core/test_physics_core.py::test_a_gap_in_accelerometer_data_does_not_fake_a_huge_wheel_acceleration',
            ],
            'the section 7.2 table loop by loop',
        ),
        'seed 7': (
            'seed',
            [
                'tests/core/test_physics_core.py::test_the_minimal_profile_skips_slip_and_diagnostics',
            ],
            '',
        ),
        'seed 8': (
            'seed',
            [
                'tests/core/test_physics_core.py::test_a_teleporting_vision_frame_is_rejected_rather_than_believed',
                'tests/core/test_physics_core.py::test_an_accepted_vision_frame_restores_confidence_without_moving_the_pose',
                'tests/core/test_physics_core.py::test_a_velocity_observation_is_only_accepted_once_there_is_an_estimate_to_fuse_with',
                'tests/core/test_physics_core.py::test_range_bearing_and_contact_observations_only_reset_staleness',
                'tests/core/test_physics_core.py::test_the_launch_state_leads_the_robot_by_the_configured_release_delay',
                'tests/core/test_prediction.py::test_constant_acceleration_matches_the_textbook_integrals',
                'tests/core/test_prediction.py::test_decayed_acceleration_follows_the_closed_form_solution',
            ],
            'deviation: the VelocityObservation/Applied topic is not published (not among the reference topics Physics Core keeps, docs/core.md; docs/compatibility.md, Smaller differences)',
        ),
        'seed 9': (
            'seed',
            [
                'tests/core/test_physics_core.py::test_reset_clears_everything_but_the_rejection_count',
            ],
            '',
        ),
        'seed 10': (
            'seed',
            [
                'tests/core/test_physics_core.py::test_bad_configuration_is_rejected',
                'tests/core/test_physics_core.py::test_a_core_needs_a_robot_and_a_sample_needs_a_pose',
            ],
            'the pull-mode poseSource error is not ported ([J]: the daemon is push-only); no clock argument to pass null',
        ),
    },
}
