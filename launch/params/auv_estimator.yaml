# DR, EKF and PF of auv1 on the sensor topics; models from the mission file.
mission: launch/params/auv1_models.yaml
vehicle: auv1
