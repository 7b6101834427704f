(define (domain onedemo)
  (:requirements :strips :typing :equality)
  (:types
    cube - item
    gripper item spot - object
  )
  (:predicates
    (is_clear_from_top ?a - item)
    (is_gripper_empty ?a - gripper)
    (is_holding ?a - gripper ?b - item)
    (is_occupying_spot ?a - item ?b - spot)
    (is_spot_empty ?a - spot)
    (is_stacked_on ?a - item ?b - item)
  )
  (:action pick_cube_from_spot
    :parameters (?gripper - gripper ?cube - cube ?spot - spot)
    :precondition (and (is_clear_from_top ?cube) (is_gripper_empty ?gripper) (is_occupying_spot ?cube ?spot))
    :effect (and (is_holding ?gripper ?cube) (is_spot_empty ?spot) (not (is_gripper_empty ?gripper)) (not (is_occupying_spot ?cube ?spot)))
  )
  (:action place_cube_on_spot
    :parameters (?gripper - gripper ?cube - cube ?spot - spot)
    :precondition (and (is_clear_from_top ?cube) (is_holding ?gripper ?cube) (is_spot_empty ?spot))
    :effect (and (is_gripper_empty ?gripper) (is_occupying_spot ?cube ?spot) (not (is_holding ?gripper ?cube)) (not (is_spot_empty ?spot)))
  )
  (:action stack_cube_on_cube
    :parameters (?gripper - gripper ?cube1 - cube ?cube2 - cube)
    :precondition (and (is_clear_from_top ?cube1) (is_clear_from_top ?cube2) (is_holding ?gripper ?cube1) (not (= ?cube1 ?cube2)))
    :effect (and (is_gripper_empty ?gripper) (is_stacked_on ?cube1 ?cube2) (not (is_clear_from_top ?cube2)) (not (is_holding ?gripper ?cube1)))
  )
  (:action unstack_cube_from_cube
    :parameters (?gripper - gripper ?cube1 - cube ?cube2 - cube)
    :precondition (and (is_clear_from_top ?cube1) (is_gripper_empty ?gripper) (is_stacked_on ?cube1 ?cube2) (not (= ?cube1 ?cube2)))
    :effect (and (is_clear_from_top ?cube2) (is_holding ?gripper ?cube1) (not (is_gripper_empty ?gripper)) (not (is_stacked_on ?cube1 ?cube2)))
  )
)
