# models/m2.pep: the paper's Pi_M2 (Bobe, Ipate, Niculescu, EPTCS 2023, section 4), k = 6 sensors.
# Written for pytest-enps in PeP syntax; loads in PeP unchanged.
#   weightLeft  = sum_i weightLeft_i  * prox_i,   leftSpeed  = cruiseSpeed * weightLeft  + f(weightLeft)  * cruiseSpeed
#   weightRight = sum_i weightRight_i * prox_i,   rightSpeed = cruiseSpeed * weightRight + f(weightRight) * cruiseSpeed
#   with f(x) = 1 if x = 0 else 0, written (x == 0).
# Membranes m = 3k + 3: s (speeds), w (weighted sums), s_c (cruise speed), and per sensor i: c_i, s_i, w_i.
# The paper's typo fixed: Pr_{c_i} must feed x_{w_l}/x_{w_r} of membrane w, not x_{s_l}/x_{s_r}.
# Binding as for m1.pep.  H order follows the authors' Model 2.pep.
pi_m2 = {
    H = {s, w, c_1, c_2, c_3, c_4, c_5, c_6, s_1, s_2, s_3, s_4, s_5, s_6, w_1, w_2, w_3, w_4, w_5, w_6, s_c};

    structure = [s [w [c_1 [s_1 ]s_1 [w_1 ]w_1 ]c_1 [c_2 [s_2 ]s_2 [w_2 ]w_2 ]c_2 [c_3 [s_3 ]s_3 [w_3 ]w_3 ]c_3 [c_4 [s_4 ]s_4 [w_4 ]w_4 ]c_4 [c_5 [s_5 ]s_5 [w_5 ]w_5 ]c_5 [c_6 [s_6 ]s_6 [w_6 ]w_6 ]c_6 [s_c ]s_c ]w ]s;

    # s: x_{s_l} = lw, x_{s_r} = rw; 0*x_{s_l}*x_{s_r} clears both each step
    s = {
        var = {lw, rw};
        pr = {0 * lw * rw -> 1|lw + 1|rw};
        var0 = (0, 0);
    };

    # w: x_{w_l} = weightLeft, x_{w_r} = weightRight, e_w = ew;
    #    x_{s_c}*x_{w_l} + f(x_{w_l})*x_{s_c} -> x_{s_l}, likewise right
    w = {
        var = {weightLeft, weightRight};
        E = {ew};
        pr = {cruiseSpeed * weightLeft + ((weightLeft == 0) * cruiseSpeed) [ew -> ] 1|lw};
        pr = {cruiseSpeed * weightRight + ((weightRight == 0) * cruiseSpeed) [ew -> ] 1|rw};
        var0 = (0, 0);
        E0 = (0);
    };

    # c_1: x_{c_1,s_l} = csl1, x_{c_1,s_r} = csr1, x_{c_1,w_l} = cwl1, x_{c_1,w_r} = cwr1, e_{c_1} = ec1;
    #      weightLeft_1*prox_1 -> weightLeft, weightRight_1*prox_1 -> weightRight
    c_1 = {
        var = {csl1, csr1, cwl1, cwr1};
        E = {ec1};
        pr = {csl1 * cwl1 [ec1 -> ] 1|weightLeft};
        pr = {csr1 * cwr1 [ec1 -> ] 1|weightRight};
        var0 = (0, 0, 0, 0);
        E0 = (0);
    };

    # c_2: x_{c_2,s_l} = csl2, x_{c_2,s_r} = csr2, x_{c_2,w_l} = cwl2, x_{c_2,w_r} = cwr2, e_{c_2} = ec2;
    #      weightLeft_2*prox_2 -> weightLeft, weightRight_2*prox_2 -> weightRight
    c_2 = {
        var = {csl2, csr2, cwl2, cwr2};
        E = {ec2};
        pr = {csl2 * cwl2 [ec2 -> ] 1|weightLeft};
        pr = {csr2 * cwr2 [ec2 -> ] 1|weightRight};
        var0 = (0, 0, 0, 0);
        E0 = (0);
    };

    # c_3: x_{c_3,s_l} = csl3, x_{c_3,s_r} = csr3, x_{c_3,w_l} = cwl3, x_{c_3,w_r} = cwr3, e_{c_3} = ec3;
    #      weightLeft_3*prox_3 -> weightLeft, weightRight_3*prox_3 -> weightRight
    c_3 = {
        var = {csl3, csr3, cwl3, cwr3};
        E = {ec3};
        pr = {csl3 * cwl3 [ec3 -> ] 1|weightLeft};
        pr = {csr3 * cwr3 [ec3 -> ] 1|weightRight};
        var0 = (0, 0, 0, 0);
        E0 = (0);
    };

    # c_4: x_{c_4,s_l} = csl4, x_{c_4,s_r} = csr4, x_{c_4,w_l} = cwl4, x_{c_4,w_r} = cwr4, e_{c_4} = ec4;
    #      weightLeft_4*prox_4 -> weightLeft, weightRight_4*prox_4 -> weightRight
    c_4 = {
        var = {csl4, csr4, cwl4, cwr4};
        E = {ec4};
        pr = {csl4 * cwl4 [ec4 -> ] 1|weightLeft};
        pr = {csr4 * cwr4 [ec4 -> ] 1|weightRight};
        var0 = (0, 0, 0, 0);
        E0 = (0);
    };

    # c_5: x_{c_5,s_l} = csl5, x_{c_5,s_r} = csr5, x_{c_5,w_l} = cwl5, x_{c_5,w_r} = cwr5, e_{c_5} = ec5;
    #      weightLeft_5*prox_5 -> weightLeft, weightRight_5*prox_5 -> weightRight
    c_5 = {
        var = {csl5, csr5, cwl5, cwr5};
        E = {ec5};
        pr = {csl5 * cwl5 [ec5 -> ] 1|weightLeft};
        pr = {csr5 * cwr5 [ec5 -> ] 1|weightRight};
        var0 = (0, 0, 0, 0);
        E0 = (0);
    };

    # c_6: x_{c_6,s_l} = csl6, x_{c_6,s_r} = csr6, x_{c_6,w_l} = cwl6, x_{c_6,w_r} = cwr6, e_{c_6} = ec6;
    #      weightLeft_6*prox_6 -> weightLeft, weightRight_6*prox_6 -> weightRight
    c_6 = {
        var = {csl6, csr6, cwl6, cwr6};
        E = {ec6};
        pr = {csl6 * cwl6 [ec6 -> ] 1|weightLeft};
        pr = {csr6 * cwr6 [ec6 -> ] 1|weightRight};
        var0 = (0, 0, 0, 0);
        E0 = (0);
    };

    # s_1: x_{s_1,1} = s1 (prox_1); 3x -> 1|x + 1|x_{c_1,s_l} + 1|x_{c_1,s_r} keeps it and copies it into c_1
    s_1 = {
        var = {s1};
        pr = {3 * s1 -> 1|s1 + 1|csl1 + 1|csr1};
        var0 = (0);
    };

    # s_2: x_{s_2,2} = s2 (prox_2); 3x -> 1|x + 1|x_{c_2,s_l} + 1|x_{c_2,s_r} keeps it and copies it into c_2
    s_2 = {
        var = {s2};
        pr = {3 * s2 -> 1|s2 + 1|csl2 + 1|csr2};
        var0 = (0);
    };

    # s_3: x_{s_3,3} = s3 (prox_3); 3x -> 1|x + 1|x_{c_3,s_l} + 1|x_{c_3,s_r} keeps it and copies it into c_3
    s_3 = {
        var = {s3};
        pr = {3 * s3 -> 1|s3 + 1|csl3 + 1|csr3};
        var0 = (0);
    };

    # s_4: x_{s_4,4} = s4 (prox_4); 3x -> 1|x + 1|x_{c_4,s_l} + 1|x_{c_4,s_r} keeps it and copies it into c_4
    s_4 = {
        var = {s4};
        pr = {3 * s4 -> 1|s4 + 1|csl4 + 1|csr4};
        var0 = (0);
    };

    # s_5: x_{s_5,5} = s5 (prox_5); 3x -> 1|x + 1|x_{c_5,s_l} + 1|x_{c_5,s_r} keeps it and copies it into c_5
    s_5 = {
        var = {s5};
        pr = {3 * s5 -> 1|s5 + 1|csl5 + 1|csr5};
        var0 = (0);
    };

    # s_6: x_{s_6,6} = s6 (prox_6); 3x -> 1|x + 1|x_{c_6,s_l} + 1|x_{c_6,s_r} keeps it and copies it into c_6
    s_6 = {
        var = {s6};
        pr = {3 * s6 -> 1|s6 + 1|csl6 + 1|csr6};
        var0 = (0);
    };

    # w_1: x_{w_1,w_l} = weightLeft1, x_{w_1,w_r} = weightRight1, e_{w_1} = ew1; keeps each weight, copies it into c_1
    w_1 = {
        var = {weightLeft1, weightRight1};
        E = {ew1};
        pr = {2 * weightLeft1 [ew1 -> ] 1|weightLeft1 + 1|cwl1};
        pr = {2 * weightRight1 [ew1 -> ] 1|weightRight1 + 1|cwr1};
        var0 = (0, 0);
        E0 = (0);
    };

    # w_2: x_{w_2,w_l} = weightLeft2, x_{w_2,w_r} = weightRight2, e_{w_2} = ew2; keeps each weight, copies it into c_2
    w_2 = {
        var = {weightLeft2, weightRight2};
        E = {ew2};
        pr = {2 * weightLeft2 [ew2 -> ] 1|weightLeft2 + 1|cwl2};
        pr = {2 * weightRight2 [ew2 -> ] 1|weightRight2 + 1|cwr2};
        var0 = (0, 0);
        E0 = (0);
    };

    # w_3: x_{w_3,w_l} = weightLeft3, x_{w_3,w_r} = weightRight3, e_{w_3} = ew3; keeps each weight, copies it into c_3
    w_3 = {
        var = {weightLeft3, weightRight3};
        E = {ew3};
        pr = {2 * weightLeft3 [ew3 -> ] 1|weightLeft3 + 1|cwl3};
        pr = {2 * weightRight3 [ew3 -> ] 1|weightRight3 + 1|cwr3};
        var0 = (0, 0);
        E0 = (0);
    };

    # w_4: x_{w_4,w_l} = weightLeft4, x_{w_4,w_r} = weightRight4, e_{w_4} = ew4; keeps each weight, copies it into c_4
    w_4 = {
        var = {weightLeft4, weightRight4};
        E = {ew4};
        pr = {2 * weightLeft4 [ew4 -> ] 1|weightLeft4 + 1|cwl4};
        pr = {2 * weightRight4 [ew4 -> ] 1|weightRight4 + 1|cwr4};
        var0 = (0, 0);
        E0 = (0);
    };

    # w_5: x_{w_5,w_l} = weightLeft5, x_{w_5,w_r} = weightRight5, e_{w_5} = ew5; keeps each weight, copies it into c_5
    w_5 = {
        var = {weightLeft5, weightRight5};
        E = {ew5};
        pr = {2 * weightLeft5 [ew5 -> ] 1|weightLeft5 + 1|cwl5};
        pr = {2 * weightRight5 [ew5 -> ] 1|weightRight5 + 1|cwr5};
        var0 = (0, 0);
        E0 = (0);
    };

    # w_6: x_{w_6,w_l} = weightLeft6, x_{w_6,w_r} = weightRight6, e_{w_6} = ew6; keeps each weight, copies it into c_6
    w_6 = {
        var = {weightLeft6, weightRight6};
        E = {ew6};
        pr = {2 * weightLeft6 [ew6 -> ] 1|weightLeft6 + 1|cwl6};
        pr = {2 * weightRight6 [ew6 -> ] 1|weightRight6 + 1|cwr6};
        var0 = (0, 0);
        E0 = (0);
    };

    # s_c: x_{s_c} = cruiseSpeed; x_{s_c} -> 1|x_{s_c} keeps it (w reads it each step)
    s_c = {
        var = {cruiseSpeed};
        pr = {cruiseSpeed -> 1|cruiseSpeed};
        var0 = (0);
    };
}
