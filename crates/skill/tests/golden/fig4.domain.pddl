(define (domain fig4)
  (:requirements :strips :typing)
  (:types gripper spot item - object cube cylinder - item)
  (:predicates
    (holding ?a - gripper ?b - item)
    (on_top ?a ?b - item)
    (close_to ?a ?b - item)
    (has ?a ?b)
    (is_a_cube ?a - item)
    (is_a_cylinder ?a - item)
    (is_a_gripper ?a - gripper))

  (:action stack
    :parameters (?g - gripper ?x - cylinder ?y ?z - cube)
    :precondition (and
      (is_a_gripper ?g)
      (is_a_cylinder ?x)
      (is_a_cube ?y)
      (is_a_cube ?z)
      (close_to ?z ?y)
      (holding ?g ?x))
    :effect (and
      (on_top ?x ?y)
      (on_top ?x ?z)
      (not (holding ?g ?x))))
)
