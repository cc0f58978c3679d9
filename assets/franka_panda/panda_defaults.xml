<!-- Franka Emika Panda: compiler settings, default classes and visual meshes (assets/franka_panda/PROVENANCE.md).
     Included at the top of every Franka scene, before the <worldbody> that includes panda_body.xml. -->
<mujoco>
  <compiler angle="radian" meshdir="meshes" autolimits="true"/>

  <default>
    <default class="panda">
      <joint axis="0 0 1" armature="0.1" damping="0" range="-2.8973 2.8973"/>
      <default class="panda_finger">
        <joint type="slide" axis="0 1 0" range="0 0.04"/>
      </default>
      <default class="panda_visual">
        <geom type="mesh" contype="0" conaffinity="0" group="2" rgba="0.92 0.93 0.93 1"/>
      </default>
      <!-- Robot colliders touch the scene (contype 1) but not each other (contype 0): primitives only, cheap on
           MuJoCo Warp. -->
      <default class="panda_collision">
        <geom contype="0" conaffinity="1" group="3" condim="3" friction="1 0.005 0.0001" rgba="0.5 0.6 0.7 0.4"/>
      </default>
    </default>
  </default>

  <asset>
    <mesh name="link0" file="link0.stl"/>
    <mesh name="link1" file="link1.stl"/>
    <mesh name="link2" file="link2.stl"/>
    <mesh name="link3" file="link3.stl"/>
    <mesh name="link4" file="link4.stl"/>
    <mesh name="link5" file="link5.stl"/>
    <mesh name="link6" file="link6.stl"/>
    <mesh name="link7" file="link7.stl"/>
    <mesh name="hand" file="hand.stl"/>
    <mesh name="finger" file="finger.stl"/>
  </asset>
</mujoco>
