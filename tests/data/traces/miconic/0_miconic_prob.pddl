


(define (problem mixed_f3_p3_u0_v0_d0_a0_n0_a0_b0_n0_f0)
   (:domain miconic)
   (:objects p0 p1 p2 - passenger
             f0 f1 f2 - floor)


(:init
(above f0 f1)
(above f0 f2)

(above f1 f2)



(origin p0 f2)
(destin p0 f0)

(origin p1 f2)
(destin p1 f1)

(origin p2 f0)
(destin p2 f2)






(lift_at f0)
)


(:goal


(and
(served p0)
(served p1)
(served p2)
))
)


