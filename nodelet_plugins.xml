<library path="lib/libppos_nodelets">
  <class name="ppos/SimNodelet" type="ppos::nodes::SimNodelet" base_class_type="nodelet::Nodelet">
    <description>ppos_sim as a nodelet: N MuJoCo environments stepped in lockstep or realtime.</description>
  </class>
  <class name="ppos/TrainerNodelet" type="ppos::nodes::TrainerNodelet" base_class_type="nodelet::Nodelet">
    <description>ppos_trainer as a nodelet: online PPO/PPORB/PPOS training with a get_action service.</description>
  </class>
  <class name="ppos/PolicyNodelet" type="ppos::nodes::PolicyNodelet" base_class_type="nodelet::Nodelet">
    <description>ppos_policy as a nodelet: serves a saved checkpoint.</description>
  </class>
</library>
