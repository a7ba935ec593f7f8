/*---------------------------------------------------------------------------*\
  =========                 |
  \\      /  F ield         | OpenFOAM: The Open Source CFD Toolbox
   \\    /   O peration     |
    \\  /    A nd           | www.openfoam.com
     \\/     M anipulation  |
-------------------------------------------------------------------------------
    Copyright (C) 2026 pysilo developers
-------------------------------------------------------------------------------
License
    This file is part of pysilo, built on OpenFOAM.

    This is free software: you can redistribute it and/or modify it
    under the terms of the GNU General Public License as published by
    the Free Software Foundation, either version 3 of the License, or
    (at your option) any later version.

    It is distributed in the hope that it will be useful, but WITHOUT
    ANY WARRANTY; without even the implied warranty of MERCHANTABILITY or
    FITNESS FOR A PARTICULAR PURPOSE.  See the GNU General Public License
    for more details.

    You should have received a copy of the GNU General Public License
    along with OpenFOAM.  If not, see <http://www.gnu.org/licenses/>.

\*---------------------------------------------------------------------------*/

#include "pseudoDilatancy.H"
#include "muILaw.H"
#include "fvc.H"
#include "fvm.H"
#include "upwind.H"
#include "EulerDdtScheme.H"
#include "gaussConvectionScheme.H"
#include "zeroGradientFvPatchFields.H"
#include "gravityMeshObject.H"
#include "granularPhase.H"

// * * * * * * * * * * * * Private Member Functions  * * * * * * * * * * * * //

void Foam::granular::pseudoDilatancy::read(const dictionary& dict)
{
    active_ = dict.getOrDefault<bool>("active", false);

    if (!active_)
    {
        return;
    }

    phiMax_ = dict.get<scalar>("phi_max");
    phiMin_ = dict.get<scalar>("phi_min");
    phiGrad_ = dict.get<scalar>("phi_grad");
    pName_ = dict.getOrDefault<word>("p", "p");
    dilatationBound_ = dict.getOrDefault<scalar>("dilatation_bound", 0.4);
    relaxationStrain_ = dict.getOrDefault<scalar>("relaxation_strain", 0.1);
    unresolvedLayers_ = dict.getOrDefault<scalar>("unresolved_layers", 1);
    onsetStart_ = dict.getOrDefault<scalar>("onsetStart", 0);
    onsetTime_ = dict.getOrDefault<scalar>("onsetTime", 0);

    if
    (
        phiMin_ <= 0 || phiMin_ > phiMax_ || phiMax_ > 1 || phiGrad_ < 0
     || relaxationStrain_ < 0 || dilatationBound_ < 0 || unresolvedLayers_ < 0
     || onsetTime_ < 0
    )
    {
        FatalIOErrorInFunction(dict)
            << "dilatancy needs 0 < phi_min <= phi_max <= 1, phi_grad >= 0"
            << ", relaxation_strain >= 0, dilatation_bound >= 0 and"
            << " unresolved_layers >= 0, onsetTime >= 0; got phi_min "
            << phiMin_
            << ", phi_max " << phiMax_ << ", phi_grad " << phiGrad_
            << ", relaxation_strain " << relaxationStrain_
            << ", dilatation_bound " << dilatationBound_
            << ", unresolved_layers " << unresolvedLayers_
            << ", onsetTime " << onsetTime_ << exit(FatalIOError);
    }

    const dictionary& phaseDict = mixture_.subDict(mixture_.phase1Name());
    const word model(phaseDict.get<word>("transportModel"));
    const dictionary& coeffs = phaseDict.optionalSubDict(model + "Coeffs");
    law_.reset(new muILaw(coeffs));
    rhoS_ = law_->rhos();

    // Base model recovered: the constant phase density is phi_max's
    const scalar rho1 = mixture_.rho1().value();
    const scalar rhoAir = mixture_.rho2().value();
    const scalar expected = phiMax_*rhoS_.value() + (1 - phiMax_)*rhoAir;

    if (mag(rho1 - expected) > 1e-6*expected)
    {
        FatalIOErrorInFunction(phaseDict)
            << "with dilatancy the " << mixture_.phase1Name()
            << " phase's rho must be phi_max rho_s + (1 - phi_max) rho_air = "
            << expected << "; got " << rho1 << exit(FatalIOError);
    }
}


void Foam::granular::pseudoDilatancy::allocate()
{
    const fvMesh& mesh = U_.mesh();
    const word phase(mixture_.phase1Name());
    const volScalarField& alpha1 = mixture_.alpha1();

    auto field = [&](const word& name, IOobject::readOption r,
                     IOobject::writeOption w, const dimensionedScalar& value)
    {
        return autoPtr<volScalarField>::New
        (
            IOobject(name, mesh.time().timeName(), mesh, r, w),
            mesh,
            value,
            zeroGradientFvPatchScalarField::typeName
        );
    };

    packing_ = field
    (
        "packing", IOobject::NO_READ, IOobject::AUTO_WRITE,
        dimensionedScalar("phi_max", dimless, phiMax_)
    );
    rho1_ = field
    (
        "rho." + phase, IOobject::READ_IF_PRESENT, IOobject::AUTO_WRITE,
        mixture_.rho1()
    );
    rho1_->oldTime();
    alphaRho1_ = field
    (
        "alphaRho." + phase, IOobject::NO_READ, IOobject::NO_WRITE,
        dimensionedScalar(dimDensity, Zero)
    );
    alphaRho1_() = max(alpha1, scalar(0))*rho1_();
    dilatation_ = field
    (
        "dilatation", IOobject::NO_READ, IOobject::AUTO_WRITE,
        dimensionedScalar(dimless/dimTime, Zero)
    );
    dilatationPressureDerivative_ = field
    (
        "dilatationPressureDerivative", IOobject::NO_READ, IOobject::NO_WRITE,
        dimensionedScalar(dimless/dimTime/dimPressure, Zero)
    );
    pStar_ = field
    (
        "pDilatancy", IOobject::NO_READ, IOobject::NO_WRITE,
        dimensionedScalar(dimPressure, Zero)
    );
    stressDensity_ = field
    (
        "stressDensity", IOobject::NO_READ, IOobject::NO_WRITE,
        mixture_.rho1()
    );
    inertialNumber_ = field
    (
        "inertialNumber", IOobject::NO_READ, IOobject::AUTO_WRITE,
        dimensionedScalar(dimless, Zero)
    );
    alphaRhoPhi1_ = autoPtr<surfaceScalarField>::New
    (
        IOobject
        (
            "alphaRhoPhi." + phase, mesh.time().timeName(), mesh,
            IOobject::NO_READ, IOobject::NO_WRITE
        ),
        mesh,
        dimensionedScalar(dimMass/dimTime, Zero)
    );
}


// * * * * * * * * * * * * * * * * Constructors  * * * * * * * * * * * * * * //

Foam::granular::pseudoDilatancy::pseudoDilatancy
(
    const immiscibleIncompressibleTwoPhaseMixture& mixture,
    const volVectorField& U,
    const surfaceScalarField& phi
)
:
    mixture_(mixture),
    U_(U),
    phi_(phi),
    // read() sets every coefficient (and its default) for an active model
    active_(false),
    phiMax_(1),
    phiMin_(1),
    phiGrad_(0),
    onsetStart_(0),
    onsetTime_(0),
    dilatationBound_(0),
    relaxationStrain_(0),
    unresolvedLayers_(0),
    rhoS_("rho_s", dimDensity, 1)
{
    read(mixture.subOrEmptyDict("dilatancy"));

    if (active_)
    {
        Info<< "Pseudo-dilatancy: phi_max " << phiMax_ << ", phi_min "
            << phiMin_ << ", phi_grad " << phiGrad_ << ", relaxation strain "
            << relaxationStrain_ << ", dilatation bound " << dilatationBound_
            << ", unresolved pressure " << unresolvedLayers_
            << " grain layers' weight" << endl;
        allocate();
    }
}


Foam::scalar Foam::granular::pseudoDilatancy::phiGrad() const
{
    if (onsetTime_ <= 0)
    {
        return phiGrad_;
    }
    const scalar t = U_.mesh().time().value();
    return phiGrad_*min(max((t - onsetStart_)/onsetTime_, scalar(0)), scalar(1));
}


// * * * * * * * * * * * * * * Member Functions  * * * * * * * * * * * * * * //

void Foam::granular::pseudoDilatancy::correct()
{
    if (!active_)
    {
        return;
    }

    const fvMesh& mesh = U_.mesh();
    const volScalarField& p = mesh.lookupObject<volScalarField>(pName_);
    const scalar phiGrad = this->phiGrad();

    // The viscosity's own shear rate and I, so that the packing and the
    // friction follow one inertial number where the pressure is resolved
    const volScalarField gammaDot(mixture_.nuModel1().strainRate());
    const volScalarField pPlus(max(p, dimensionedScalar(dimPressure, Zero)));
    inertialNumber_() = law_->I(gammaDot, pPlus);

    // Below the weight of about one layer of grains, phi_max rho_s |g| d,
    // a continuum's pressure does not resolve the grains' contacts, and
    // there I(p) -> infinity would send the packing's target to phi_min
    // wherever a heap's or an insert's underside pressure touches zero;
    // the step's next pressure answers with a rise, and the pressure
    // alternates from step to step and can run away (docs/extensions.md,
    // "Unresolved pressure"). So the packing's target is taken at
    // max(p, p_u), and below p_u the grains are not compacted towards it
    // in proportion to p/p_u: a free jet keeps the packing it left with.
    const meshObjects::gravity& g = meshObjects::gravity::New(mesh.time());
    const dimensionedScalar pUnresolved
    (
        "pUnresolved",
        dimPressure,
        unresolvedLayers_*phiMax_*rhoS_.value()*mag(g.value())
       *law_->d().value()
    );
    const volScalarField Ipacking
    (
        law_->I(gammaDot, max(p, pUnresolved))
    );

    // The packing, and bulk density, that the local I calls for
    const dimensionedScalar densityContrast(rhoS_ - mixture_.rho2());
    const volScalarField rho1Eq
    (
        mixture_.rho2()
      + max
        (
            phiMax_ - phiGrad*Ipacking,
            dimensionedScalar("phi_min", dimless, phiMin_)
        )*densityContrast
    );

    // The grains relax towards rho1Eq over a shear strain gamma_c,
    // D(rho_1)/Dt = (rho1Eq - rho_1)|gd|/gamma_c, taken implicitly over the
    // step from the density they arrived with (rho_1 at the old time, itself
    // transported): a relaxation rate |gd|/(gamma_c + |gd| dt). With
    // gamma_c = 0 they reach rho1Eq within the step, a relaxation time of
    // dt: Q then falls with dt and has no small-step limit
    // (docs/extensions.md). The rate is bounded by dilatation_bound |gd| (a
    // dilatancy angle): the dilatation is taken from the last corrector's
    // shear rate, and where it exceeds about |gd| the lag's feedback through
    // the velocity runs away within a few steps (docs/extensions.md, "The
    // dilatation bound").
    const volScalarField& alpha1 = mixture_.alpha1();
    const volScalarField& rho1Old = rho1_->oldTime();
    const dimensionedScalar deltaT(mesh.time().deltaT());
    const volScalarField relaxationRate
    (
        gammaDot
       /(relaxationStrain_ + gammaDot*deltaT + dimensionedScalar("small", dimless, VSMALL))
    );

    // Only the bulk (alpha >= 0.5) dilates: an interface cell's shear rate
    // is mostly the air's
    const volScalarField bulk(granularPhase::bulk(alpha1));
    volScalarField& dilatation = dilatation_();
    dilatation = -bulk*(rho1Eq - rho1Old)/rho1Old*relaxationRate;
    if (pUnresolved.value() > 0)
    {
        // p/p_u, not p+/p_u: continued below p = 0 (a tension pulls the
        // grains apart), the dilatation is linear in p across p = 0, as the
        // pressure equation's slope below takes it
        const volScalarField compaction(neg(dilatation));
        dilatation *=
            scalar(1) - compaction
          + compaction*min(p/pUnresolved, scalar(1));
    }
    const volScalarField dilatationBound(dilatationBound_*bulk*gammaDot);
    dilatation = max(min(dilatation, dilatationBound), -dilatationBound);

    // d(dilatation)/dp, which the pressure equation takes implicitly, as a
    // compressible solver takes its psi. Above p_u it is that of rho1Eq's
    // packing, d(phi)/dp = phi_grad I/(2 p), where the packing's target is
    // above phi_min; below p_u a compaction's p/p_u. It is kept where the
    // dilatation bound clips: the term dS/dp (p - p*) vanishes as the
    // pressure settles, so it only damps the change of p from step to step,
    // and without it a cell held at the bound saw a constant source, its
    // pressure overshot past the bound's other side, and the pressure
    // alternated (docs/extensions.md, "Unresolved pressure").
    const volScalarField::Internal& pInt = p();
    const scalarField& Ic = Ipacking.primitiveField();
    const scalarField& rate = relaxationRate.primitiveField();
    const scalarField& rhoEq = rho1Eq.primitiveField();
    const scalar pu = pUnresolved.value();
    scalarField& dSdp = dilatationPressureDerivative_().primitiveFieldRef();

    forAll(dSdp, celli)
    {
        if (alpha1[celli] < granularPhase::bulkAlpha)
        {
            dSdp[celli] = 0;
        }
        else if (pInt[celli] > max(pu, SMALL))
        {
            dSdp[celli] =
                phiMax_ - phiGrad*Ic[celli] > phiMin_
              ? -1/rho1Old[celli]*densityContrast.value()*rate[celli]
               *phiGrad*Ic[celli]/(2*pInt[celli])
              : 0;
        }
        else if (pu > 0)
        {
            const scalar atUnresolved =
                -(rhoEq[celli] - rho1Old[celli])/rho1Old[celli]*rate[celli];
            dSdp[celli] = atUnresolved < 0 ? atUnresolved/pu : 0;
        }
        else
        {
            dSdp[celli] = 0;
        }
    }

    pStar_() = p;
}


Foam::tmp<Foam::fvScalarMatrix> Foam::granular::pseudoDilatancy::dilatation
(
    volScalarField& p_rgh,
    const volScalarField& rhoGh
) const
{
    // S(p) = S* + dS/dp (p - p*), p = p_rgh + rho gh
    const volScalarField::Internal& dSdp = dilatationPressureDerivative_()();

    return
        fvm::Sp(dSdp, p_rgh)
      + dilatation_()() + dSdp*(rhoGh() - pStar_()());
}


void Foam::granular::pseudoDilatancy::mixtureDensity
(
    volScalarField& rho
) const
{
    if (active_)
    {
        rho == mixture_.alpha1()*rho1_() + mixture_.alpha2()*mixture_.rho2();
    }
}


void Foam::granular::pseudoDilatancy::correctDensity
(
    volScalarField& rho,
    surfaceScalarField& rhoPhi
)
{
    if (!active_)
    {
        return;
    }

    const fvMesh& mesh = U_.mesh();
    const volScalarField& alpha1 = mixture_.alpha1();
    const volScalarField& alpha2 = mixture_.alpha2();
    const dimensionedScalar& rho1c = mixture_.rho1();
    const dimensionedScalar& rho2 = mixture_.rho2();
    volScalarField& rho1 = rho1_();
    volScalarField& alphaRho1 = alphaRho1_();

    // The phase-1 volume flux that interFoam's rhoPhi was built from
    const surfaceScalarField alphaPhi1((rhoPhi - phi_*rho2)/(rho1c - rho2));

    // The grains' mass, carried conservatively by that flux with the new
    // rho_1 upwind (implicit): rho_1 is then a weighted mean of its old
    // value and its upwind neighbours', so it stays bounded even in a cell
    // that passes on more than it held within the step, where an explicit
    // update extrapolates (and the bounds' clip then removed grain mass).
    // A vanishing Sp keeps the rows of empty cells without flux regular.
    const dimensionedScalar emptyCell
    (
        "emptyCell", dimless/dimTime, 1e-12/mesh.time().deltaTValue()
    );
    fvScalarMatrix rho1Eqn
    (
        fv::EulerDdtScheme<scalar>(mesh).fvmDdt(alpha1, rho1)
      + fv::gaussConvectionScheme<scalar>
        (
            mesh,
            alphaPhi1,
            upwind<scalar>(mesh, alphaPhi1)
        ).fvmDiv(alphaPhi1, rho1)
      + fvm::Sp(emptyCell, rho1)
     ==
        emptyCell*rho1_->oldTime()
    );
    // fvSolution's rho.<phase> entry
    rho1Eqn.solve();

    const surfaceScalarField rho1f
    (
        upwind<scalar>(mesh, alphaPhi1).interpolate(rho1)
    );
    alphaRho1 = max(alpha1, scalar(0))*rho1;

    // The bounds on rho_1, kept as a guard against what the solver's
    // tolerance leaves
    const scalar rhoMin = rho2.value() + phiMin_*(rhoS_ - rho2).value();
    const scalar rhoMax = rho2.value() + phiMax_*(rhoS_ - rho2).value();
    scalarField& r1 = rho1.primitiveFieldRef();
    scalarField& ar1 = alphaRho1.primitiveFieldRef();
    const scalar transportedMass = gSum(ar1*mesh.V().field());

    forAll(r1, celli)
    {
        r1[celli] = min(max(r1[celli], rhoMin), rhoMax);
        ar1[celli] = max(alpha1[celli], scalar(0))*r1[celli];
    }
    rho1.correctBoundaryConditions();
    alphaRho1.correctBoundaryConditions();

    // What the bounds on rho_1 added to the transported grain mass: small
    // where alpha's dilatation and the grains' transport agree
    const scalar grainMass = gSum(ar1*mesh.V().field());
    Info<< "Dilatancy: grain mass " << grainMass
        << ", added by the bounds " << grainMass - transportedMass << endl;

    packing_() = (rho1 - rho2)/(rhoS_ - rho2);

    alphaRhoPhi1_() = alphaPhi1*rho1f;
    rhoPhi = alphaPhi1*(rho1f - rho2) + phi_*rho2;
    mixtureDensity(rho);

    const volScalarField limitedAlpha1(min(max(alpha1, scalar(0)), scalar(1)));
    stressDensity_() = limitedAlpha1*rho1c + (scalar(1) - limitedAlpha1)*rho2;
}


// ************************************************************************* //
