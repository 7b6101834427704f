(define (problem task)
  (:domain onedemo)
  (:objects
    green red yellow - cube
    o-gripper - gripper
    spot_1 spot_2 spot_3 - spot
  )
  (:init
    (is_clear_from_top green)
    (is_clear_from_top red)
    (is_gripper_empty o-gripper)
    (is_occupying_spot red spot_2)
    (is_occupying_spot yellow spot_1)
    (is_spot_empty spot_3)
    (is_stacked_on green yellow)
  )
  (:goal (and
    (is_clear_from_top yellow)
    (is_occupying_spot green spot_3)
    (is_spot_empty spot_1)
    (is_spot_empty spot_2)
    (is_stacked_on red green)
    (is_stacked_on yellow red)
  ))
)
